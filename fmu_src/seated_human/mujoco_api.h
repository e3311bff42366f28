/* MuJoCo as the FMU's C code sees it: include this instead of <mujoco/mujoco.h>.
 *
 * linux64: <mujoco/mujoco.h>, the functions linked from libmujoco (RPATH $ORIGIN).
 *
 * win64: SeatedHuman.dll does not import mujoco.dll (an import would be resolved by the
 * Windows loader's search by name, from the host's directory, not the FMU's). platform.c
 * loads the mujoco.dll beside SeatedHuman.dll by its full path and fills sm_mujoco, a table
 * of the MuJoCo functions this FMU calls, with GetProcAddress; the macros below make each
 * call `mj_step(m, d)` a call through that table, so the model code is the same for both
 * platforms. The toolchain keeps the two lists in step: a MuJoCo function called but not in
 * SM_MUJOCO_FUNCTIONS fails to link (no import library, undefined __imp_<name>), one in the
 * list without its macro here fails to compile in the model code (no such member). */
#ifndef SEATMODEL_MUJOCO_API_H
#define SEATMODEL_MUJOCO_API_H

#include <mujoco/mujoco.h>

/* libmujoco's thread-local log handler: not in the public headers (MuJoCo's Python
 * bindings use it the same way). Installs `handler` for the calling thread only, in
 * priority over the global one, and returns the previous thread-local handler. */
MJAPI mjfLogHandler _mjPRIVATE_setTlsLogHandler(mjfLogHandler handler);

#ifdef _WIN32
/* Every MuJoCo function the FMU calls (platform.c resolves them by these names). */
#define SM_MUJOCO_FUNCTIONS(X)                                                              \
    X(mj_version) X(mj_versionString) X(_mjPRIVATE_setTlsLogHandler) X(mju_warning)        \
    X(mju_error) X(mj_defaultVFS) X(mj_addBufferVFS) X(mj_deleteVFS) X(mj_loadXML)          \
    X(mj_saveModel) X(mj_deleteModel) X(mj_makeData) X(mj_deleteData) X(mj_resetData)      \
    X(mj_name2id) X(mj_id2name) X(mj_stateSize) X(mj_getState) X(mj_setState)              \
    X(mj_forward) X(mj_step) X(mj_step1) X(mj_step2) X(mju_mulQuat) X(mju_quat2Vel)        \
    X(mju_quat2Mat) X(mj_contactForce) X(mju_cross) X(mju_zero)

typedef struct {
#define SM_MUJOCO_MEMBER(f) __typeof__(&f) f;
    SM_MUJOCO_FUNCTIONS(SM_MUJOCO_MEMBER)
#undef SM_MUJOCO_MEMBER
} SmMujocoApi;

extern SmMujocoApi sm_mujoco; /* filled by sm_mujoco_load (platform.c) */

#ifndef SM_MUJOCO_TABLE /* platform.c fills the table under the real names */
#define mj_version (sm_mujoco.mj_version)
#define mj_versionString (sm_mujoco.mj_versionString)
#define _mjPRIVATE_setTlsLogHandler (sm_mujoco._mjPRIVATE_setTlsLogHandler)
#define mju_warning (sm_mujoco.mju_warning)
#define mju_error (sm_mujoco.mju_error)
#define mj_defaultVFS (sm_mujoco.mj_defaultVFS)
#define mj_addBufferVFS (sm_mujoco.mj_addBufferVFS)
#define mj_deleteVFS (sm_mujoco.mj_deleteVFS)
#define mj_loadXML (sm_mujoco.mj_loadXML)
#define mj_saveModel (sm_mujoco.mj_saveModel)
#define mj_deleteModel (sm_mujoco.mj_deleteModel)
#define mj_makeData (sm_mujoco.mj_makeData)
#define mj_deleteData (sm_mujoco.mj_deleteData)
#define mj_resetData (sm_mujoco.mj_resetData)
#define mj_name2id (sm_mujoco.mj_name2id)
#define mj_id2name (sm_mujoco.mj_id2name)
#define mj_stateSize (sm_mujoco.mj_stateSize)
#define mj_getState (sm_mujoco.mj_getState)
#define mj_setState (sm_mujoco.mj_setState)
#define mj_forward (sm_mujoco.mj_forward)
#define mj_step (sm_mujoco.mj_step)
#define mj_step1 (sm_mujoco.mj_step1)
#define mj_step2 (sm_mujoco.mj_step2)
#define mju_mulQuat (sm_mujoco.mju_mulQuat)
#define mju_quat2Vel (sm_mujoco.mju_quat2Vel)
#define mju_quat2Mat (sm_mujoco.mju_quat2Mat)
#define mj_contactForce (sm_mujoco.mj_contactForce)
#define mju_cross (sm_mujoco.mju_cross)
#define mju_zero (sm_mujoco.mju_zero)
#endif
#endif

#endif
