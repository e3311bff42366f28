"""The continuous parameters as a program over the MJCF: one model text for both runtimes.

:func:`~seatmodel.scene.build_scene` writes the MJCF of one occupant on one seat. The
enumeration parameters (contact model, posture, backrest support) change its structure; the
continuous ones (``body.mass``, ``body.stature``, ``contact.friction``, ``solver.dt`` and
MB_shear's restraint parameters, resolved into one effective value per restraint parameter
by :func:`seatmodel.seat.restraints.resolve`) change numbers only, each by a
scaling law of the builder: positions and sizes are affine in stature, masses proportional
to mass, inertias and hinge stiffness to mass x stature^2, and so on. Every such number is a
linear function of the :data:`FEATURE_NAMES` of the parameters.

:class:`ParametricModel` holds that function for one combination of the enumerations: the
MJCF text with a slot for every parameter-dependent number, the slot values at the default
parameters and their coefficients per feature. :func:`parametric_model` finds the
coefficients by building the model at sample parameter sets (least squares) and checks them
against fresh builds at other parameter sets to within a few rounding steps of the printed
MJCF (:data:`CHECK_QUANTA`); a builder that
stops being linear in its features fails here, naming the number.

The Python API (:class:`~seatmodel.simulator.Simulator`) and the native FMU
(``fmu_src/seated_human``, files described in ``docs/native_fmu.md``) both evaluate this
program in the same order and compile the same text, so they hold bit-identical models; at
the default parameters the text is numerically the builder's own MJCF.
"""

from __future__ import annotations

import functools
import itertools
import json
import re
from dataclasses import dataclass, fields

import numpy as np

from .config import FIELD_OF, ModelConfig
from .control import ModelTuning, model_tuning
from .interface import PARAMETER_BY_NAME, SHIPPED_VALUE
from .runtime import FEATURE_NAMES, RESTRAINT_FEATURES
from .scene import build_scene
from .seat.restraints import LEGACY, PARAMETER_NAMES as RESTRAINT_PARAMETERS
from .seat.restraints import default_values, resolve


SLOT = "@@"
"""Marks a parameter-dependent number in the MJCF text of a :class:`ParametricModel`."""

_NUMBER = re.compile(r"(?<![\w.@])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
_CONTINUOUS = {name: FIELD_OF[name] for name in (
    "body.mass", "body.stature", "contact.friction", *LEGACY.values(), "solver.dt",
    *RESTRAINT_PARAMETERS)}
N_FIT, N_CHECK = 40, 12
"""Sample parameter sets for the fit and for the check of a :class:`ParametricModel`."""
CHECK_QUANTA = 10.0
"""A slot may differ from a fresh build by this many rounding steps of the printed number
(the builder prints 9 significant digits; the samples it is fitted to carry that rounding).
A number that is not linear in the features misses by orders of magnitude more."""


def features(config: ModelConfig, restraint_defaults) -> np.ndarray:
    """The :data:`FEATURE_NAMES` of ``config``'s continuous parameters (SI units); restraint
    parameters at -1 take ``restraint_defaults`` (parameter name -> value)."""
    s, m, f = config.stature_m, config.body_mass_kg, config.friction
    restraint = resolve(config.restraint_parameters(), restraint_defaults)
    return np.array([s, m, m * s * s, f, max(f, 1.0),
                     *(restraint[n] for n in RESTRAINT_PARAMETERS), config.timestep_s])


def _restraint_defaults_of(reference: np.ndarray) -> dict[str, float]:
    """The restraint defaults held in a reference feature vector."""
    first = FEATURE_NAMES.index(RESTRAINT_FEATURES[0])
    return {n: float(reference[first + k]) for k, n in enumerate(RESTRAINT_PARAMETERS)}


def at_defaults(config: ModelConfig) -> bool:
    """True if every continuous parameter of ``config`` is the contract's default."""
    return all(getattr(config, attr) == float(PARAMETER_BY_NAME[name].start)
               for name, attr in _CONTINUOUS.items())


def _default_config(contact_model: str, posture: str, support: str) -> ModelConfig:
    values = {_CONTINUOUS[name]: float(PARAMETER_BY_NAME[name].start) for name in _CONTINUOUS}
    return ModelConfig(contact_model=contact_model, posture=posture, backrest_support=support,
                       **values)


@dataclass(frozen=True)
class ParametricModel:
    """The MJCF of one enumeration combination as a function of the continuous parameters.

    ``pieces`` is the text around the slots (one more piece than slots); slot k holds
    ``values[k] + sum_j coefficients[k, j] * (features_j - reference_j)``, accumulated over
    j in order, or for the slots in ``copies`` the feature itself, written as ``%.17g``.
    """

    pieces: tuple[str, ...]
    reference: np.ndarray
    values: np.ndarray
    coefficients: np.ndarray
    copies: tuple[tuple[int, int, int], ...] = ()
    """(slot, feature index, sign): slots that are a parameter itself (``solver.dt``, the
    friction, the restraint values): ``sign * feature`` exactly, not the linear form."""

    @property
    def n_slots(self) -> int:
        return len(self.pieces) - 1

    def slot_values(self, config: ModelConfig) -> np.ndarray:
        """The slot numbers for ``config`` (the C runtime evaluates them the same way; a
        restraint parameter at -1 takes its feature's reference value)."""
        phi = features(config, _restraint_defaults_of(self.reference))
        v = self.values.copy()
        for j in range(len(FEATURE_NAMES)):
            v = v + self.coefficients[:, j] * (phi[j] - self.reference[j])
        for slot, j, sign in self.copies:
            v[slot] = sign * phi[j]
        return v

    def xml(self, config: ModelConfig) -> str:
        """The MJCF of ``config`` (its enumerations must be those of this model)."""
        out = [self.pieces[0]]
        for x, piece in zip(self.slot_values(config), self.pieces[1:]):
            out.append("%.17g" % x)
            out.append(piece)
        return "".join(out)

    def skeleton(self) -> str:
        """The MJCF with :data:`SLOT` for every slot (the FMU's ``<base>.xml``)."""
        if any(SLOT in p for p in self.pieces):
            raise ValueError(f"the MJCF contains the slot marker {SLOT!r} itself")
        return SLOT.join(self.pieces)

    def program(self) -> str:
        """The parameter program as text (the FMU's ``<base>.par``)."""
        lines = ["seatmodel-parametric 1",
                 f"features {len(FEATURE_NAMES)} " + " ".join(FEATURE_NAMES),
                 "reference " + " ".join("%.17g" % x for x in self.reference),
                 f"slots {self.n_slots}"]
        for v, row in zip(self.values, self.coefficients):
            lines.append(" ".join("%.17g" % x for x in (v, *row)))
        lines.append(f"copies {len(self.copies)}")
        lines += [f"{slot} {j} {sign}" for slot, j, sign in self.copies]
        return "\n".join(lines) + "\n"


def _split(xml: str) -> tuple[list[str], list[str]]:
    """(text pieces, number tokens) of an MJCF text."""
    return _NUMBER.split(xml), _NUMBER.findall(xml)


def _print_quantum(token: str) -> float:
    """The rounding step of a printed number (half of it is the largest rounding error)."""
    mantissa = token.lower().split("e")[0].lstrip("+-")
    exponent = int(token.lower().split("e")[1]) if "e" in token.lower() else 0
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (exponent - decimals)


def _sample_configs(base: ModelConfig, n: int, seed: int) -> list[ModelConfig]:
    """``n`` parameter sets drawn uniformly over the contract's ranges (deterministic)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        values = {}
        for name, attr in _CONTINUOUS.items():
            var = PARAMETER_BY_NAME[name]
            if name in LEGACY.values():  # resolved into the per-point features
                values[attr] = SHIPPED_VALUE
                continue
            low = var.min if var.explicit_min is None else var.explicit_min
            values[attr] = float(rng.uniform(low, var.max))
        kwargs = {f.name: getattr(base, f.name) for f in fields(ModelConfig)}
        kwargs.update(values)
        out.append(ModelConfig(**kwargs))
    return out


def fit_parametric_model(contact_model: str, posture: str, backrest_support: str,
                         tuning: ModelTuning) -> ParametricModel:
    """Fit and check the :class:`ParametricModel` of one combination (see the module doc).

    Raises ``ValueError`` if a build changes the MJCF's structure or a number does not follow
    the features within the MJCF's printed precision.
    """
    base = _default_config(contact_model, posture, backrest_support)
    pieces0, tokens0 = _split(build_scene(base, tuning).xml)
    v0 = np.array([float(t) for t in tokens0])
    defaults = default_values(posture, backrest_support, tuning)
    phi0 = features(base, defaults)

    def sample(configs: list[ModelConfig]) -> tuple[np.ndarray, np.ndarray, list[list[str]]]:
        d_phi, d_val, toks = [], [], []
        for config in configs:
            pieces, tokens = _split(build_scene(config, tuning).xml)
            if pieces != pieces0:
                raise ValueError(f"{contact_model}/{posture}/{backrest_support}: the MJCF's "
                                 f"structure changes with the continuous parameters ({config})")
            d_phi.append(features(config, defaults) - phi0)
            d_val.append(np.array([float(t) for t in tokens]) - v0)
            toks.append(tokens)
        return np.array(d_phi), np.array(d_val), toks

    d_phi, d_val, fit_tokens = sample(_sample_configs(base, N_FIT, seed=1))
    varying = np.flatnonzero(np.abs(d_val).max(axis=0) > 0)
    if np.linalg.matrix_rank(d_phi) < len(FEATURE_NAMES):
        raise ValueError("the sample parameter sets do not separate the features")
    coef_varying, *_ = np.linalg.lstsq(d_phi, d_val[:, varying], rcond=None)
    model = ParametricModel(
        pieces=tuple(_rejoin(pieces0, tokens0, varying)), reference=phi0,
        values=v0[varying], coefficients=np.ascontiguousarray(coef_varying.T),
        copies=_copies(varying, [tokens0, *fit_tokens], [phi0, *(phi0 + d_phi)]))
    # the fit is as good as its noisiest sample: the coarsest rounding step of each number
    quantum = np.array([max(_print_quantum(t[i]) for t in [tokens0, *fit_tokens])
                        for i in varying])
    checks = _sample_configs(base, N_CHECK, seed=2)
    _, _, check_tokens = sample(checks)
    for config, tokens in zip(checks, check_tokens):
        got = model.slot_values(config)
        for k, i in enumerate(varying):
            want = float(tokens[i])
            tol = CHECK_QUANTA * max(quantum[k], _print_quantum(tokens[i])) + 1e-12
            if abs(got[k] - want) > tol:
                raise ValueError(f"{contact_model}/{posture}/{backrest_support}: number "
                                 f"{i} ({tokens0[i]} at the defaults) is not linear in the "
                                 f"features {FEATURE_NAMES}: {got[k]!r} instead of {want!r} "
                                 f"for {config}")
    return model


def _copies(varying: np.ndarray, tokens: list[list[str]],
            phis: list[np.ndarray]) -> tuple[tuple[int, int, int], ...]:
    """Slots printed as a parameter itself (or its negative) in every sample."""
    out = []
    for k, i in enumerate(varying):
        for j, sign in itertools.product(range(len(FEATURE_NAMES)), (1, -1)):
            if all(t[i] == f"{sign * float(phi[j]):.9g}" for t, phi in zip(tokens, phis)):
                out.append((k, j, sign))
                break
    return tuple(out)


def _rejoin(pieces: list[str], tokens: list[str], varying: np.ndarray) -> list[str]:
    """Text pieces around the varying numbers only (constant numbers go back into the text)."""
    keep = set(int(i) for i in varying)
    out, cur = [], pieces[0]
    for i, tok in enumerate(tokens):
        if i in keep:
            out.append(cur)
            cur = pieces[i + 1]
        else:
            cur = cur + tok + pieces[i + 1]
    out.append(cur)
    return out


@functools.lru_cache(maxsize=64)
def _cached(contact_model: str, posture: str, backrest_support: str,
            tuning_json: str) -> ParametricModel:
    tuning = ModelTuning.from_dict(json.loads(tuning_json))
    return fit_parametric_model(contact_model, posture, backrest_support, tuning)


def parametric_model(contact_model: str, posture: str, backrest_support: str,
                     tuning: ModelTuning | None = None) -> ParametricModel:
    """The :class:`ParametricModel` of a combination with ``tuning`` (default: the shipped
    calibration); fitted once per process and combination."""
    if tuning is None:
        tuning = model_tuning(posture, contact_model, backrest_support)
    key = json.dumps(tuning.to_dict(), sort_keys=True)
    return _cached(contact_model, posture, backrest_support, key)
