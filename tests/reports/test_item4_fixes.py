"""Issue 11, item 4: a broken spec module fails loudly; the CLI's report names and ``--set`` on lists and strings.

(The tests live here because they belong to the same issue as the report tests.)
"""

import json
import subprocess
import sys

import pytest

from orbitdeck import cli
from orbitdeck.jobs.specs import SPEC_MODELS, SpecError
from orbitdeck.reports import REPORTS


@pytest.mark.parametrize("module", ["orbitdeck.jobs.specs.control", "orbitdeck.jobs.specs.formation"])
def test_a_broken_spec_module_fails_loudly(module):
    """Spec modules are imported per kind at first use (start-up, issue 13); a broken one must still fail loudly:
    the service's start (``create_app`` → ``load_all``) and a run of that kind raise, and the kind stays listed."""
    # sys.modules[name] = None makes ``import name`` raise ImportError, as a broken module would
    kind = module.rsplit(".", 1)[1]
    code = (f"import sys; sys.modules[{module!r}] = None\n"
            "import orbitdeck.jobs.specs as s\n"
            f"print({kind!r} in s.SPEC_MODELS)\n"
            "for call in (s.load_all, lambda: s.parse_spec({'kind': %r})):\n"
            "    try:\n        call()\n    except ImportError as e:\n        print('ImportError')\n"
            "    else:\n        print('no error')\n"
            "from orbitdeck.api.app import create_app\n"
            "try:\n    create_app()\nexcept ImportError:\n    print('ImportError')\n") % kind
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "ImportError", "ImportError", "ImportError"], out.stdout


def test_every_kind_is_registered():
    # test plugins (tests/api/selftest_kind.py) may add kinds when imported by other tests in the same run
    assert {"propagate", "control", "formation"} <= set(SPEC_MODELS)


def test_report_help_names_the_registered_reports(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name in REPORTS:
        assert name in text
    assert "thesis-control" in text and ", control," not in text


def test_set_path_indexes_lists_and_creates_objects():
    spec = {"initial": {"cartesian": {"r_km": [1.0, 2.0, 3.0]}}}
    cli._set_path(spec, "initial.cartesian.r_km.1", 5.5)
    cli._set_path(spec, "controller.weights.w3", 2)
    assert spec == {"initial": {"cartesian": {"r_km": [1.0, 5.5, 3.0]}}, "controller": {"weights": {"w3": 2}}}


@pytest.mark.parametrize("path", ["initial.cartesian.r_km.3", "initial.cartesian.r_km.x", "initial.cartesian.r_km.0.y"])
def test_set_path_on_a_list_says_what_is_wrong(path):
    spec = {"initial": {"cartesian": {"r_km": [1.0, 2.0, 3.0]}}}
    with pytest.raises(SpecError) as exc:
        cli._set_path(spec, path, 1.0)
    assert exc.value.errors[0]["loc"].startswith("initial.cartesian.r_km")


def test_set_values_are_json_or_else_plain_strings():
    assert cli._set_value("1") == 1 and cli._set_value("[1, 2]") == [1, 2] and cli._set_value("true") is True
    assert cli._set_value('"stm"') == "stm" and cli._set_value("stm") == "stm"


def test_run_with_set_on_a_list_item_and_a_bare_string(tmp_path):
    out = tmp_path / "r.json"
    rc = cli.main(["run", "--preset", "paper-pco", "--quiet", "--out", str(out), "--set", "duration_orbits=0.1",
                   "--set", "verify=cw", "--set", "samples=11"])
    assert rc == 0
    res = json.loads(out.read_text())
    assert res["spec"]["verify"] == "cw" and len(res["t_s"]) == 11
    spec = tmp_path / "s.json"
    spec.write_text(json.dumps({"kind": "propagate", "duration_days": 0.01, "output_step_s": 60,
                                "initial": {"frame": "inertial", "cartesian": {"r_km": [1837.4, 0, 0], "v_kms": [0, 0, 1.6]}},
                                "gravity": {"model": "LP165P", "degree": 2, "order": 0}}))
    rc = cli.main(["run", str(spec), "--quiet", "--out", str(out), "--set", "initial.cartesian.r_km.0=1900"])
    assert rc == 0
    assert json.loads(out.read_text())["r_inertial_km"][0][0] == pytest.approx(1900.0)
    assert cli.main(["run", str(spec), "--quiet", "--set", "initial.cartesian.r_km.7=1"]) == 2
