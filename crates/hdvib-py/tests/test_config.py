"""hdvib.Config against `hdvib config show` and the CLI's --set/--config messages."""

import copy

import numpy as np
import pytest

import hdvib


def test_presets_are_the_cli_list(cli):
    listed = cli("config", "list").stdout.splitlines()
    assert [line.split()[0] for line in listed] == list(hdvib.presets())
    for line, (name, description) in zip(listed, hdvib.presets().items()):
        assert line[7:] == description


def test_set_chains_and_mutates():
    cfg = hdvib.Config.preset("exp2")
    assert cfg.set("mesh.stiffness", 2.5e5) is cfg
    assert cfg.get("mesh.stiffness") == 2.5e5
    assert cfg.get("operation.input_speed_rpm") == 4000.0
    assert cfg.provenance == {"preset": "exp2", "config_file": None, "overrides": ["mesh.stiffness=250000.0"]}
    assert "exp2" in repr(cfg) and "mesh.stiffness=250000.0" in repr(cfg)
    other = cfg.copy()
    other.set("mesh.stiffness", 3e5)
    assert cfg.get("mesh.stiffness") == 2.5e5
    assert copy.deepcopy(cfg) == cfg != other


def test_values_are_rendered_as_toml_literals():
    cfg = hdvib.Config()
    x = 0.1 + 0.2  # a float whose shortest repr has 17 digits
    cfg.set("mesh.stiffness", x).set("operation.load", "constant").set("simulation.periods", np.int64(3))
    cfg.set("cam.support_stiffness", [1e8, 2e8, 3.5e6]).set("simulation.threads", 1)
    assert cfg.get("mesh.stiffness") == x
    assert cfg.get("operation.load") == "constant"
    assert cfg.get("simulation.periods") == 3 and isinstance(cfg.get("simulation.periods"), int)
    assert cfg.get("cam.support_stiffness") == [1e8, 2e8, 3.5e6]
    assert cfg.provenance["overrides"][:2] == ["mesh.stiffness=0.30000000000000004", 'operation.load="constant"']
    assert isinstance(cfg.get("mesh"), dict) and cfg.get("mesh")["stiffness"] == x
    with pytest.raises(KeyError, match="its sections are drive, operation"):
        cfg.get("mesh.nope")
    with pytest.raises(TypeError):
        cfg.set("mesh.stiffness", object())
    assert "simulation.sample_rate" in cfg.keys()


def test_to_toml_is_config_show(cli, tmp_path):
    cfg = hdvib.Config.preset("exp3").set("mesh.stiffness", 3e5).set("operation.load", "constant")
    shown = cli("config", "show", "--preset", "exp3", "--set", "mesh.stiffness=300000.0",
                "--set", 'operation.load="constant"').stdout
    assert cfg.to_toml() == shown
    # It reads back, as a file or as text.
    path = tmp_path / "c.toml"
    path.write_text(shown)
    from_file = hdvib.Config.from_toml(path)
    assert from_file == cfg and from_file.provenance["config_file"] == str(path)
    assert hdvib.Config.from_toml(str(path)) == cfg
    from_text = hdvib.Config.from_toml("[mesh]\nstiffness = 3e5\n", preset="exp3")
    assert from_text.get("mesh.stiffness") == 3e5 and from_text.provenance["config_file"] == "<text>"
    assert hdvib.Config.from_toml(path).to_toml() == cli("config", "show", "--config", path).stdout.replace(
        "from preset exp1", "from preset exp1"
    )


def test_errors_carry_the_cli_messages(cli_error, tmp_path):
    cases = [
        ("mesh.stiffness", -1, "mesh.stiffness=-1"),
        ("mesh.nope", 1, "mesh.nope=1"),
        ("operation.load", "bogus", 'operation.load="bogus"'),
        ("simulation.periods", 1.5, "simulation.periods=1.5"),
        ("drive.flexspline_teeth", 300, "drive.flexspline_teeth=300"),
    ]
    for key, value, argument in cases:
        cfg = hdvib.Config()
        with pytest.raises(hdvib.ConfigError) as e:
            cfg.set(key, value)
        assert isinstance(e.value, ValueError) and isinstance(e.value, hdvib.HdvibError)
        assert str(e.value) == cli_error("config", "show", "--set", argument)
        assert cfg == hdvib.Config() and cfg.provenance["overrides"] == []
    with pytest.raises(hdvib.ConfigError) as e:
        hdvib.Config.preset("exp9")
    assert str(e.value) == cli_error("config", "show", "--preset", "exp9")
    with pytest.raises(hdvib.ConfigError) as e:
        hdvib.Config.from_toml("missing.toml")
    assert str(e.value) == cli_error("config", "show", "--config", "missing.toml", cwd=tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text("[mesh]\nstiffness = \n")
    with pytest.raises(hdvib.ConfigError) as e:
        hdvib.Config.from_toml(bad)
    assert str(e.value) == cli_error("config", "show", "--config", bad)
    with pytest.raises(hdvib.ConfigError, match="<text>"):
        hdvib.Config.from_toml("[mesh]\nstiffness = 'x'\n")


def test_set_bounds_nesting_and_size():
    # A list that contains itself, or a nesting deeper than any key takes, is a ConfigError
    # (a ValueError) naming the key, not a crash by recursion; the config is unchanged.
    cfg = hdvib.Config()
    before = cfg.copy()
    looped = [1.0]
    looped.append(looped)
    with pytest.raises(ValueError, match=r"config value for mesh\.series: .*nested more than 16 deep"):
        cfg.set("mesh.series", looped)
    deep = 1.0
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(ValueError, match=r"config value for mesh\.series: .*nested more than 16 deep"):
        cfg.set("mesh.series", deep)
    looped_dict = {"kind": "tooth"}
    looped_dict["self"] = looped_dict
    with pytest.raises(ValueError, match=r"config value for faults: .*nested more than 16 deep"):
        cfg.set("faults", [looped_dict])
    # Ten million elements (or many short lists that add up) are refused before any is written.
    with pytest.raises(ValueError, match=r"config value for operation\.load_table: more than 100000 list/dict elements"):
        cfg.set("operation.load_table", [0.0] * 10_000_000)
    with pytest.raises(ValueError, match=r"config value for operation\.load_table: more than 100000"):
        cfg.set("operation.load_table", [[float(i), 1.0] for i in range(40_000)])
    assert isinstance(hdvib.errors.ConfigError("x"), ValueError)
    assert cfg == before
    # Within the bounds a nesting is converted as before (and checked by the config's rules).
    with pytest.raises(hdvib.errors.ConfigError) as e:
        cfg.set("mesh.series", [[[1.0]]])
    assert "nested" not in str(e.value)
    cfg.set("operation.load_table", [[float(i), 1.0] for i in range(3)])
    assert cfg.get("operation.load_table") == [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]]


def _odd_value(rng, depth=0):
    """A random Python value of the kinds a user might pass to Config.set: numbers of every
    size and sign (NaN, infinities, huge ints), strings, None, bytes, nested lists, tuples and
    dicts (some deeper than the bound), numpy scalars and arrays."""
    kind = rng.integers(0, 12) if depth < 20 else rng.integers(0, 6)
    if kind == 0:
        return float(rng.choice([0.0, -0.0, 1e-300, -1e300, 1e308, 5e-324, np.nan, np.inf, -np.inf]))
    if kind == 1:
        return float(rng.normal() * 10.0 ** rng.integers(-30, 30))
    if kind == 2:
        return int(rng.integers(-(2**62), 2**62)) * int(rng.choice([1, 2**70]))
    if kind == 3:
        return "".join(chr(int(c)) for c in rng.integers(32, 0x2FFF, size=int(rng.integers(0, 40))))
    if kind == 4:
        return rng.choice([None, True, False, b"bytes", object()])
    if kind == 5:
        return np.float32(rng.normal()) if rng.random() < 0.5 else np.int64(rng.integers(-5, 5))
    if kind == 6:
        return np.arange(int(rng.integers(0, 6)), dtype=float)
    if kind in (7, 8):
        return [_odd_value(rng, depth + 1) for _ in range(int(rng.integers(0, 4)))]
    if kind == 9:
        return tuple(_odd_value(rng, depth + 1) for _ in range(int(rng.integers(0, 3))))
    keys = ["kind", "part", "position", "width", "depth", "x", 3]
    return {rng.choice(keys): _odd_value(rng, depth + 1) for _ in range(int(rng.integers(0, 4)))}


def test_set_takes_any_python_value_or_refuses_it_in_one_line():
    # A seeded fuzz of Config.set over every key: each value is taken (and then the config
    # still builds its TOML) or refused with an hdvib error (ConfigError/TypeError) of one line
    # that names the key; never a crash, a hang or another exception. The counts are printed
    # for the record (pytest -s).
    rng = np.random.default_rng(20261223)
    keys = hdvib.Config().keys()
    tried = accepted = refused = 0
    for _ in range(1500):
        key = keys[int(rng.integers(0, len(keys)))]
        value = _odd_value(rng)
        cfg = hdvib.Config()
        tried += 1
        try:
            cfg.set(key, value)
        except (hdvib.errors.ConfigError, TypeError) as e:
            refused += 1
            text = str(e)
            assert "\n" not in text, text
            assert len(text) <= 2000, text[:200]
            assert key in text or key.split(".")[0] in text, (key, text)
            continue
        accepted += 1
        cfg.to_toml()
    print(f"Config.set fuzz: {tried} tried, {accepted} taken, {refused} refused, 0 failing")
    assert tried == accepted + refused and refused > 0 and accepted > 0
