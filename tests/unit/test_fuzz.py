"""Property-based fuzzing of the config loader, --set parser, CLI and analysis functions.

Each input either works or raises the package's own InputError with a
message; the CLI answers 0 or 2 with one `error:` line, never a traceback.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from slipdamp.analysis import (
    afdp,
    csd,
    frf,
    harmonic_dissipation,
    hysteresis_area,
    psd,
    se_rms_band,
)
from slipdamp.cli import main
from slipdamp.config import load_config
from slipdamp.config.loader import validate
from slipdamp.errors import InputError

FUZZ = settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)

KEYS = [
    "geometry.length_mm",
    "geometry.width_mm",
    "geometry.layers_mm",
    "material.youngs_modulus_gpa",
    "material.density_kg_m3",
    "material.poisson_ratio",
    "mesh.nx",
    "mesh.ny",
    "mesh.nz_per_layer",
    "contact.mu",
    "contact.mu_static",
    "contact.mu_dynamic",
    "contact.elastic_slip_fraction",
    "contact.elastic_slip_mm",
    "contact.penalty_scale",
    "excitation.kind",
    "excitation.amplitude_n",
    "excitation.f_start_hz",
    "excitation.f_end_hz",
    "excitation.duration_s",
    "excitation.point_mm",
    "solver.kind",
    "solver.time_step_safety",
    "output.sample_rate_hz",
    "debond",
    "nonsense.key",
]

scalars = st.one_of(
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.booleans(),
)
values = st.recursive(
    scalars,
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=6), c, max_size=3),
    max_leaves=8,
)


def toml_literal(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return (
            "nan"
            if math.isnan(v)
            else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
        )
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_literal(x) for x in v) + "]"
    return "{" + ", ".join(f'"{k}" = {toml_literal(x)}' for k, x in v.items()) + "}"


def _ok_or_input_error(fn):
    try:
        fn()
    except InputError as exc:
        assert str(exc) and ":" in str(exc)


@FUZZ
@given(st.sampled_from(KEYS), values)
def test_set_override_values(key, value):
    _ok_or_input_error(
        lambda: load_config(None, [f"{key}={toml_literal(value)}"], case="transverse-20")
    )


@FUZZ
@given(st.text(max_size=60))
def test_set_override_raw_text(item):
    _ok_or_input_error(lambda: load_config(None, [item], case="pristine"))


@FUZZ
@given(
    st.dictionaries(
        st.sampled_from(
            [
                "geometry",
                "mesh",
                "contact",
                "excitation",
                "solver",
                "output",
                "material",
                "debond",
                "x",
            ]
        ),
        values,
        max_size=4,
    )
)
def test_validate_random_documents(doc):
    _ok_or_input_error(lambda: validate(doc))


@FUZZ
@given(st.binary(max_size=200))
def test_config_file_garbage(tmp_path_factory, blob):
    p = tmp_path_factory.mktemp("f") / "c.toml"
    p.write_bytes(blob)
    _ok_or_input_error(lambda: load_config(p))


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=30))
def test_cli_validate_never_tracebacks(capsys, item):
    rc = main(["validate", "--case", "pristine", "--set", item])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc in (0, 2)
    if rc == 2:
        assert len(err) == 1 and err[0].startswith("error:")


arrays = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), max_size=64).map(np.array),
    st.integers(0, 64).map(np.zeros),
    st.integers(0, 64).map(lambda n: np.full(n, 3.0)),
)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # overflow of huge values is allowed
@FUZZ
@given(arrays, arrays, st.floats(0.0, 1e4), st.floats(0.0, 1e3))
def test_analysis_functions_work_or_raise_input_error(x, y, fs, f1):
    _ok_or_input_error(lambda: psd(x, fs))
    _ok_or_input_error(lambda: csd(x, y, fs))
    _ok_or_input_error(lambda: frf(x, y, fs))
    _ok_or_input_error(lambda: harmonic_dissipation(x, y, fs, f1, n_max=2, loops=False))
    _ok_or_input_error(lambda: hysteresis_area(x, y))
    _ok_or_input_error(lambda: se_rms_band(x, fs, f1))
    _ok_or_input_error(lambda: afdp(x, 1.0))


@pytest.mark.parametrize("item", ["--builtin", "-x", "--"])
def test_cli_option_like_set_value_is_one_error_line(capsys, item):
    """Found by the fuzzer: `--set --builtin` made argparse exit past main()."""
    assert main(["validate", "--case", "pristine", "--set", item]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:"), err
