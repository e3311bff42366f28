"""Cost per 1 ms step of the foam check scene: flex dof full / trilinear / quadratic vs a rigid box.

Not a test. Run: ``.venv/bin/python benchmarks/bench_foam.py [--seconds 2]``.
Also reports the jointed-base case (seat base on 3 slide joints, as in the
seat model), the largest stable step with ``discrete`` and with ``Euler``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import mujoco
import numpy as np

from seatmodel.seat.foam import FoamParams, build_foam_check_scene


def _us_per_step(xml: str, seconds: float) -> tuple[float, bool]:
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    for _ in range(int(0.3 / m.opt.timestep)):  # settle the contact first
        mujoco.mj_step(m, d)
    n = int(seconds / m.opt.timestep)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    us = (time.perf_counter() - t0) / n * 1e6
    return us, bool(np.isfinite(d.qpos).all() and np.abs(d.qpos).max() < 1.0)


def _stable(params: FoamParams, integrator: str, dt: float, seconds: float = 1.0) -> bool:
    try:
        m = mujoco.MjModel.from_xml_string(
            build_foam_check_scene(params, timestep_s=dt, integrator=integrator))
    except ValueError:
        return False
    d = mujoco.MjData(m)
    for _ in range(int(seconds / dt)):
        mujoco.mj_step(m, d)
        if not np.isfinite(d.qpos).all() or np.abs(d.qpos).max() > 1.0:
            return False
    return True


def _jointed_base(xml: str) -> str:
    """Give the base 3 world-axis slide joints held by stiff position actuators."""
    joints = "".join(
        f'<joint name="seat_{a}" type="slide" axis="{v}"/>'
        for a, v in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1")))
    xml = xml.replace('<body name="base" euler="0 0 0">',
                      '<body name="base" euler="0 0 0"><inertial pos="0 0 0" mass="20" '
                      'diaginertia="1 1 1"/>' + joints, 1)
    acts = "".join(f'<position joint="seat_{a}" kp="1e6" kv="2e4"/>' for a in "xyz")
    return xml.replace("</mujoco>", f"<actuator>{acts}</actuator></mujoco>")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated time per case (s)")
    args = ap.parse_args(argv)
    base = FoamParams()
    variants = {
        "full": dataclasses.replace(base, dof="full"),
        "trilinear (2,2,1)": base,
        "quadratic (1,1,1)": dataclasses.replace(base, dof="quadratic", cellcount=(1, 1, 1)),
    }
    rigid_us, _ = _us_per_step(build_foam_check_scene(base, rigid_backrest=True), args.seconds)
    print(f"rigid box backrest: {rigid_us:8.1f} us/step")
    for name, p in variants.items():
        us, ok = _us_per_step(build_foam_check_scene(p), args.seconds)
        usj, okj = _us_per_step(_jointed_base(build_foam_check_scene(p)), args.seconds)
        print(f"foam {name:18s}: {us:8.1f} us/step (x{us / rigid_us:5.1f} rigid), finite={ok}; "
              f"on jointed base {usj:8.1f} us/step, finite={okj}")
    for name, p in variants.items():
        if name.startswith("full"):
            continue
        for integ, steps in (("discrete", (0.001, 0.002, 0.004, 0.008)),
                             ("Euler", (0.001, 0.0005, 0.0002, 0.0001))):
            ok = [dt for dt in steps if _stable(p, integ, dt)]
            print(f"foam {name:18s}: {integ:8s} stable at dt = {ok}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
