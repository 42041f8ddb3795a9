"""Config loading, named cases, overrides and validation errors."""

import tomllib

import pytest

from slipdamp.config import CASES, case_config, config_hash, load_config, to_toml, validate
from slipdamp.config.loader import apply_override, parse_override
from slipdamp.errors import InputError


@pytest.mark.parametrize("name", list(CASES))
def test_named_cases_round_trip_through_toml(name):
    cfg = case_config(name)
    again = validate(tomllib.loads(to_toml(cfg, "header")))
    assert again == cfg
    assert config_hash(again) == config_hash(cfg)


def test_default_case_values_follow_design():
    cfg = case_config("transverse-20")
    assert cfg.geometry.layers_mm == [2.0, 4.0]
    assert (cfg.mesh.nx, cfg.mesh.ny, cfg.mesh.nz_per_layer) == (60, 6, [1, 2])
    assert cfg.load_point_mm == [300.0, 30.0, 6.0]
    assert cfg.debond[0].x_mm == [120.0, 180.0] and cfg.debond[0].y_mm == [0.0, 30.0]
    assert cfg.contact.mu_s == cfg.contact.mu_d == 1.1
    assert cfg.sample_rate_hz == 20000.0
    sym = case_config("symmetric-20")
    assert sym.geometry.layers_mm == [3.0, 3.0] and sym.mesh.nz_per_layer == [2, 2]


def test_overrides_are_toml_literals_and_index_lists():
    cfg = case_config(
        "transverse-20",
        ["geometry.layers_mm=[3,3]", "mesh.nz_per_layer=[2,2]", "debond.0.x_mm=[100, 200]",
         "solver.kind=reduced", 'excitation.kind="harmonic"', "contact.mu_static=1.3"],
    )
    assert cfg.geometry.layers_mm == [3.0, 3.0]
    assert cfg.debond[0].x_mm == [100.0, 200.0]
    assert cfg.solver.kind == "reduced" and cfg.excitation.kind == "harmonic"
    assert cfg.contact.mu_s == 1.3 and cfg.contact.mu_d == 1.1


def test_parse_override_rejects_malformed():
    for bad in ["novalue", "=3", "a..b=1", "mesh.nx=[1,"]:
        with pytest.raises(InputError):
            parse_override(bad)
    d = {"debond": [{"x_mm": [0, 1]}]}
    with pytest.raises(InputError, match="out of range"):
        apply_override(d, ["debond", "3", "x_mm"], [1, 2])


@pytest.mark.parametrize(
    "override, key",
    [
        ("mesh.bogus=1", "mesh.bogus"),
        ("bogus.x=1", "bogus"),
        ("mesh.nx='60'", "mesh.nx"),
        ("mesh.nx=true", "mesh.nx"),
        ("geometry.length_mm=0", "geometry.length_mm"),
        ("geometry.width_mm=-30", "geometry.width_mm"),
        ("geometry.layers_mm=[2,-4]", "geometry.layers_mm[1]"),
        ("geometry.length_mm=inf", "geometry.length_mm"),
        ("mesh.nz_per_layer=[1,2,3]", "mesh.nz_per_layer"),
        ("debond.0.x_mm=[150, 150]", "debond[0].x_mm"),
        ("debond.0.x_mm=[200, 100]", "debond[0].x_mm"),
        ("debond.0.y_mm=[0, 31]", "debond[0].y_mm"),
        ("debond.0.interface=2", "debond[0].interface"),
        ("debond.0.interface=0", "debond[0].interface"),
        ("contact.mu=-0.1", "contact.mu"),
        ("contact.mu_static=0.5", "contact.mu_static"),
        ("contact.elastic_slip_mm=0.001", None),  # valid alone
        ("excitation.f_end_hz=5", "excitation.f_end_hz"),
        ("excitation.point_mm=[301, 0, 0]", "excitation.point_mm"),
        ("excitation.point_mm=[1, 2]", "excitation.point_mm"),
        ("excitation.kind='chirp'", "excitation.kind"),
        ("solver.kind='implicit'", "solver.kind"),
        ("solver.time_step_safety=0", "solver.time_step_safety"),
        ("output.sample_rate_hz=4000", "output.sample_rate_hz"),
    ],
)
def test_invalid_values_name_their_key(override, key):
    if key is None:
        case_config("transverse-20", [override])
        return
    with pytest.raises(InputError) as info:
        case_config("transverse-20", [override])
    assert info.value.where == key, str(info.value)


def test_both_elastic_slip_definitions_refused():
    with pytest.raises(InputError) as info:
        case_config(
            "pristine", ["contact.elastic_slip_mm=1e-5", "contact.elastic_slip_fraction=0.005"]
        )
    assert info.value.where == "contact.elastic_slip_mm"


def test_unreadable_and_malformed_files_name_the_file(tmp_path):
    with pytest.raises(InputError) as info:
        load_config(tmp_path / "missing.toml")
    assert info.value.where.endswith("missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"[mesh\nnx = 3")
    with pytest.raises(InputError, match="invalid TOML"):
        load_config(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(InputError, match="cannot read"):
        load_config(binary)


def test_file_overrides_case_defaults(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[mesh]\nnx = 30\n\n[[debond]]\ninterface = 1\nx_mm = [0, 50]\ny_mm = [0, 30]\n")
    cfg = load_config(p, ["mesh.ny=4"])
    assert (cfg.mesh.nx, cfg.mesh.ny, cfg.mesh.nz_per_layer) == (30, 4, [1, 2])
    assert len(cfg.debond) == 1
