/* The CPython C API functions the seatmodel FMU bridge calls, as a table of pointers.
 *
 * The FMU's shared library links no Python symbol (a native host loads it before any
 * Python exists in the process; the Python to use is chosen at run time). Every API
 * function is therefore looked up once with dlsym, in the running interpreter (Python
 * host such as fmpy) or in the libpython the loader started (native host), and called
 * as py.Name(...). Python.h is used for the types and the inline macros that touch no
 * symbol (PyList_SET_ITEM, PyTuple_SET_ITEM, PyType_Check, PySequence_Fast_ITEMS ...);
 * reference counting goes through py.Py_IncRef / py.Py_DecRef (Py_DECREF would link
 * _Py_Dealloc). tests/fmu/test_build.py checks with nm that no Py symbol is undefined.
 */
#ifndef SEATMODEL_PYAPI_H
#define SEATMODEL_PYAPI_H

#include <Python.h>

#define SEATMODEL_PY_FUNCTIONS(X)                                                          \
    X(Py_IsInitialized)                                                                    \
    X(Py_GetVersion)                                                                       \
    X(_Py_IsFinalizing)                                                                    \
    X(PyGILState_Ensure)                                                                   \
    X(PyGILState_Release)                                                                  \
    X(Py_IncRef)                                                                           \
    X(Py_DecRef)                                                                           \
    X(PyImport_ImportModule)                                                               \
    X(PyObject_GetAttr)                                                                    \
    X(PyObject_GetAttrString)                                                              \
    X(PyObject_VectorcallMethod)                                                           \
    X(PyObject_Call)                                                                       \
    X(PyObject_IsTrue)                                                                     \
    X(PyObject_IsSubclass)                                                                 \
    X(PyObject_Str)                                                                        \
    X(PyObject_RichCompareBool)                                                            \
    X(PyUnicode_InternFromString)                                                          \
    X(PyUnicode_FromString)                                                                \
    X(PyUnicode_DecodeFSDefault)                                                           \
    X(PyUnicode_AsUTF8AndSize)                                                             \
    X(PyUnicode_Join)                                                                      \
    X(PyList_New)                                                                          \
    X(PyList_Insert)                                                                       \
    X(PyList_SetSlice)                                                                     \
    X(PySequence_Contains)                                                                 \
    X(PySequence_Fast)                                                                     \
    X(PyTuple_New)                                                                         \
    X(PyDict_New)                                                                          \
    X(PyDict_SetItemString)                                                                \
    X(PyDict_Next)                                                                         \
    X(PyModule_GetDict)                                                                    \
    X(PyLong_FromUnsignedLong)                                                             \
    X(PyLong_FromLong)                                                                     \
    X(PyLong_AsLong)                                                                       \
    X(PyFloat_FromDouble)                                                                  \
    X(PyFloat_AsDouble)                                                                    \
    X(PyBool_FromLong)                                                                     \
    X(PyBytes_FromStringAndSize)                                                           \
    X(PyBytes_AsStringAndSize)                                                             \
    X(PyErr_Occurred)                                                                      \
    X(PyErr_Fetch)                                                                         \
    X(PyErr_NormalizeException)                                                            \
    X(PyErr_Clear)                                                                         \
    X(PySys_GetObject)

typedef struct {
#define SEATMODEL_PY_FIELD(name) __typeof__(&name) name;
    SEATMODEL_PY_FUNCTIONS(SEATMODEL_PY_FIELD)
#undef SEATMODEL_PY_FIELD
    PyObject *None; /* &_Py_NoneStruct */
} SeatmodelPyApi;

/* Filled by loader_ensure_python (fmu_loader.c) before any instance exists. */
extern SeatmodelPyApi py;

#endif
