"""Every registered model runs the conformance suite (new pipelines are picked up automatically)."""

import pytest

from contact_models import default_registry
from contact_models.pipelines.hertz_simple import HertzSimple
from contact_models.testing import (ConformanceError, check_contact_model, check_hertz_limit,
                                    parametrize_with_contact_checks, yield_contact_checks)

#: Cheaper-than-default parameters for slow models (the checks' physics is unchanged). None today: the
#: half-space reference at its default grid (64 cells across the patch) runs the suite in ~3 s, and its
#: Hertz margins (HalfspaceModel.hertz_limit) are those of the grid it is used with.
FAST_PARAMS: dict[str, dict] = {}

#: {model: {check: reason}} where a model genuinely cannot satisfy a check.
EXPECTED_FAILURES: dict[str, dict[str, str]] = {}


def _models():
    reg = default_registry()
    return [reg.create(name, **FAST_PARAMS.get(name, {})) for name in reg.names()]


@parametrize_with_contact_checks(_models(), expected_failures=EXPECTED_FAILURES)
def test_conformance(model, check):
    check(model)


def test_builtin_models_are_all_covered():
    names = {m.name for m in _models()}
    assert {"hertz-simple", "halfspace"} <= names


def test_check_contact_model_reports_and_raises():
    res = check_contact_model(HertzSimple(), on_fail="raise")
    assert {r["status"] for r in res} == {"passed"}
    assert {r["check"] for r in res} == {c.__name__ for c in yield_contact_checks(HertzSimple())}
    assert check_contact_model("hertz-simple")[0]["model"] == "hertz-simple"


class _TooStiff(HertzSimple):
    """A deliberately broken model: twice the Hertz force."""

    name = "too-stiff"
    description = "test double"

    def _evaluate(self, pose):
        import dataclasses
        res = super()._evaluate(pose)
        return type(res)(patches=tuple(dataclasses.replace(p, normal_force=2 * p.normal_force)
                                       for p in res.patches))


class _TooWide(HertzSimple):
    """A deliberately broken model: Hertz's force, but a patch 5 % too large (the former area band, 3 x
    hertz_rtol = 6 % for hertz-simple, let it pass)."""

    name = "too-wide"
    description = "test double"

    def _evaluate(self, pose):
        import dataclasses
        res = super()._evaluate(pose)
        return type(res)(patches=tuple(dataclasses.replace(p, area=1.05 * p.area) for p in res.patches))


class _KzIgnored(HertzSimple):
    """A deliberately broken model: declares voco-like's fixed K_z = 70 GN/m^1.5 (0.744 K_Hertz on the
    conformance case) but computes Hertz, as a voco-like that ignored its K_z would; the former symmetric
    band about Hertz, 30 % wide so that the true -26 % fitted, accepted it."""

    name = "kz-ignored"
    description = "test double"

    def hertz_limit(self, A, B, approach, material):
        from contact_models import create
        return create("voco-like").hertz_limit(A, B, approach, material)


class _KPWithoutEps(HertzSimple):
    """A deliberately broken model: declares kp-fastsim's KP expectation (+4.8 % force, +10.3 % area) but
    gives Hertz, as a KP that lost its virtual penetration would (eps = sqrt(eps_x eps_y)); the former
    bands (8 % force, 24 % area) accepted it."""

    name = "kp-without-eps"
    description = "test double"

    def hertz_limit(self, A, B, approach, material):
        from contact_models import create
        return create("kp-fastsim").hertz_limit(A, B, approach, material)


@pytest.mark.parametrize("broken, what", [(_TooWide, "area"), (_KzIgnored, "N = "), (_KPWithoutEps, "N = ")])
def test_hertz_check_catches_a_wrong_area_or_force_law(broken, what):
    with pytest.raises(ConformanceError, match=what):
        check_hertz_limit(broken())


def test_hertz_expectations_of_the_builtin_models():
    """Each model's declared Hertz-limit expectation on the conformance case (A/B = 0.652), from its method
    (derivations in the models' hertz_limit): KP +4.78 % force / +10.28 % area (eps 0.55, closed forms
    checked against a quadrature in test_kik_piotrowski), eq. (2) at rest (1 + c_e)/2 = 0.9, voco-like's
    K_z = 70 GN/m^1.5 = 0.7437 K_Hertz (area 0.7437^(2/3) = 0.8208); the margins are numerical: <= 1 % for
    the force of every model and for the area of every model but the discretised half-space (2.2/64)."""
    from contact_models.normal.hertz import hertz_stiffness
    from contact_models.testing import HERTZ_CASE, MATERIAL

    A, B, d = 1 / (2 * HERTZ_CASE["R_wheel"]), 1 / (2 * HERTZ_CASE["R_rail"]), HERTZ_CASE["approach"]
    lim = {m.name: m.hertz_limit(A, B, d, MATERIAL) for m in _models()}
    assert (lim["kp-fastsim"].force, lim["kp-fastsim"].area) == pytest.approx((1.0478, 1.1028), abs=1e-4)
    assert (lim["mubodyn-like"].force, lim["mubodyn-like"].area) == pytest.approx((0.9, 1.1028), abs=1e-4)
    r = 70e9 / hertz_stiffness(A, B, MATERIAL)
    assert (lim["voco-like"].force, lim["voco-like"].area) == pytest.approx((r, r ** (2 / 3)), rel=1e-12)
    assert r == pytest.approx(0.7437, abs=1e-4)
    for name in ("hertz-simple", "halfspace"):
        assert (lim[name].force, lim[name].area) == (1.0, 1.0)
    assert all(v.force_rtol <= 0.01 for v in lim.values())
    assert all(v.area_rtol <= 0.01 for k, v in lim.items() if k != "halfspace")
    assert lim["halfspace"].area_rtol == pytest.approx(2.2 / 64)


def test_default_hertz_limit_reads_hertz_rtol():
    """A plugin that only sets tags().hertz_rtol gets Hertz within it for force and area (the area band is no
    longer 3 x hertz_rtol): a 5 % wider patch fails a 4 % hertz_rtol."""
    from contact_models import ContactModel, ModelTags
    from contact_models.testing import MATERIAL

    class _RtolOnly(_TooWide):
        name = "rtol-only"
        hertz_limit = ContactModel.hertz_limit      # the default, as for a plugin that does not override it

        def tags(self):
            return ModelTags(hertz_rtol=0.04)

    lim = _RtolOnly().hertz_limit(1.0, 1.0, 1e-5, MATERIAL)
    assert (lim.force, lim.area, lim.force_rtol, lim.area_rtol) == (1.0, 1.0, 0.04, 0.04)
    with pytest.raises(ConformanceError, match="area"):
        check_hertz_limit(_RtolOnly())


def test_broken_model_fails_with_a_clear_message():
    with pytest.raises(ConformanceError, match="Hertz limit"):
        check_hertz_limit(_TooStiff())
    res = check_contact_model(_TooStiff(), on_fail=None)
    failed = {r["check"] for r in res if r["status"] == "failed"}
    assert "check_hertz_limit" in failed
    with pytest.warns(UserWarning) as rec:
        check_contact_model(_TooStiff(), on_fail="warn")
    assert any("check_hertz_limit" in str(w.message) for w in rec)
    res = check_contact_model(_TooStiff(), on_fail="raise",
                              expected_failures={c: "known" for c in failed})
    assert {r["status"] for r in res} <= {"passed", "xfail"}


def test_tags_select_checks():
    names = {c.__name__ for c in yield_contact_checks(HertzSimple(creep=False))}
    assert "check_creep_bounded_by_mu_n" not in names and "check_hertz_limit" in names


# -- how a plugin adds a compiled kernel (the README's example, kept runnable here) ------------------------
import numba  # noqa: E402
import numpy as np  # noqa: E402

from contact_models import ContactModel, ContactResult, ModelTags, Param  # noqa: E402
from contact_models.kernel import (A, ANGLE, B, N, PEN, PMAX, VERTICAL, CompiledKernel,  # noqa: E402
                                   patches_from_rows, run_kernel)


@numba.njit(cache=True)
def _spring_kernel(pose, data, out):  # pragma: no cover - compiled
    (prm,) = data                       # packed once in prepare: here one stiffness [N/m^1.5]
    pen = -pose[VERTICAL]               # the pose row's columns are named in contact_models.kernel
    if not pen > 0.0:
        return 0                        # no patch
    o = out[0]
    o[:] = 0.0
    o[ANGLE], o[PEN], o[N] = 0.0, pen, prm[0] * pen ** 1.5   # the columns of PATCH_COLUMNS the model knows
    o[A] = o[B] = o[PMAX] = np.nan      # what the model does not know
    return 1


class _SpringWithKernel(ContactModel):
    """A point spring N = k delta^1.5 at the profile origins: the smallest model with a kernel."""

    name = "spring-kernel"
    description = "test double: a point spring with a compiled kernel"
    parameters = {"k": Param.number("N/m^1.5", gt=0, doc="stiffness")}

    def __init__(self, k: float = 1e11):
        self.k = k

    def tags(self):
        return ModelTags(creep_forces=False, spin=False, kernel=True)

    def _prepare(self):
        self._data = (np.array([float(self.k)]),)

    def kernel(self):
        super().kernel()                # raises NotPreparedError before prepare()
        return CompiledKernel(fn=_spring_kernel, data=self._data, max_patches=1)

    def _evaluate(self, pose):          # the object path wraps the kernel's rows
        buf, n = run_kernel(self.kernel(), pose)
        return ContactResult(patches=patches_from_rows(buf, n))


def test_a_plugin_kernel_passes_the_kernel_check():
    from contact_models.testing import check_kernel_matches_object

    check_kernel_matches_object(_SpringWithKernel())
