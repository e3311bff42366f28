"""The native bridge's own behaviour, with variants of the toy slave script: a Python
exception escaping a slave method, user text with printf directives, the slave class
lookup, debug-logging filtering."""

from __future__ import annotations

import pytest
from fmpy import extract
from fmpy.fmi1 import FMICallException

from .conftest import SLAVE_SCRIPT, Instance, build_toy

pytestmark = pytest.mark.integration

ERROR = 3

RAISING = '''

def _raising_terminate(self):
    raise RuntimeError("terminate failed at 100%s %d %n percent")


ToyOscillator.terminate = _raising_terminate
'''

SECOND_CLASS = '''

class AnotherSlave(ToyOscillator):
    """A second slave class in the same module: ambiguous."""
'''


@pytest.fixture(scope="module")
def variant(tmp_path_factory):
    """Build the toy with ``extra`` source appended; returns the unzipped folder."""
    def make(extra: str, tag: str):
        base = tmp_path_factory.mktemp(tag)
        script = base / "src" / "ToyOscillator.py"
        script.parent.mkdir()
        script.write_text(SLAVE_SCRIPT.read_text() + extra)
        fmu = build_toy(base / "out", script)
        return extract(str(fmu), str(base / "unzipped"))
    return make


def test_python_exception_gives_fmi2error_with_traceback_and_instance_survives(variant):
    inst = Instance(variant(RAISING, "raising"), "raiser")
    inst.init()
    inst.run([0.001] * 3, u=1.0)
    n = len(inst.messages)
    with pytest.raises(FMICallException) as info:
        inst.fmu.terminate()
    assert info.value.status == ERROR  # not fmi2Fatal, no crash
    errors = [m for s, m in inst.messages[n:] if s == ERROR]
    assert len(errors) == 1
    text = errors[0]
    assert text.startswith("fmi2Terminate: the Python slave raised an exception:")
    assert "Traceback (most recent call last)" in text and "_raising_terminate" in text
    # the user text arrives verbatim: it was an argument of "%s", not the format
    assert "RuntimeError: terminate failed at 100%s %d %n percent" in text
    # the instance is still usable: values, a state, a reset, a new run
    assert inst.get("mass")[0] == 10.0
    state = inst.fmu.getFMUstate()
    inst.fmu.freeFMUstate(state)
    inst.fmu.reset()
    inst.init()
    assert inst.run([0.001] * 2).shape == (2, 3)
    inst.fmu.freeInstance()


def test_module_with_two_slave_classes_is_refused_with_a_message(variant):
    from ctypes import byref

    from fmpy import calloc, free, read_model_description
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                           fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    unzip_dir = variant(SECOND_CLASS, "two_classes")
    md = read_model_description(unzip_dir)
    messages = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda e, n, s, c, m: messages.append((s, m.decode())))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip_dir, modelIdentifier="ToyOscillator",
                    instanceName="ambiguous")
    with pytest.raises(Exception):
        fmu.instantiate(callbacks=cb)
    text = "\n".join(m for s, m in messages if s == ERROR)
    assert "must define exactly one subclass of pythonfmu.Fmi2Slave, found 2" in text
    assert "AnotherSlave" in text and "ToyOscillator" in text


def test_ok_messages_only_with_debug_logging(toy_dir):
    quiet = Instance(toy_dir, "quiet")  # conftest's Instance: loggingOn false
    quiet.init()
    # fmi2OK messages are dropped while debug logging is off (warnings would not be)
    assert not any("ToyOscillator: Python" in m for _, m in quiet.messages)
    quiet.fmu.freeInstance()

    loud = Instance(toy_dir, "loud")
    loud.fmu.setDebugLogging(True, [])  # delivers what fmi2Instantiate held back
    assert any("ToyOscillator: Python" in m for _, m in loud.messages)
    n = len(loud.messages)
    loud.fmu.setDebugLogging(True, ["logStatusError"])  # only that category (and worse)
    loud.init()
    assert all(s >= 1 for s, _ in loud.messages[n:])
    loud.fmu.freeInstance()


def test_instances_stepped_from_two_threads_at_once(make_instance):
    """Each call takes the GIL itself: host threads other than the creating one work."""
    import threading

    solo = {u: make_instance(f"solo{u}").init().run([0.001] * 300, u=u) for u in (1.0, -2.0)}
    insts = {u: make_instance(f"thread{u}").init() for u in (1.0, -2.0)}
    got, errors = {}, []
    barrier = threading.Barrier(2)

    def work(u):
        try:
            barrier.wait()
            got[u] = insts[u].run([0.001] * 300, u=u)
        except Exception as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(u,)) for u in insts]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not errors
    for u in insts:
        assert (got[u] == solo[u]).all()
    assert not (solo[1.0] == solo[-2.0]).all()
