"""bench_controller's own flags (bench/controller/control_bench.cc): --timestep, --set and --model
are checked before any benchmark runs, and a bad one is one line on stderr and exit code 2."""

import subprocess

import pytest


def _run(bench, *flags):
    return subprocess.run([bench, *flags, "--benchmark_list_tests=true"], capture_output=True, text=True, timeout=120)


CASES = {
    "a_rate_above_one_update_per_step": (["--timestep=0.004"],
                                         'biomorph:controller: rate: "500" must be in [1, 250] Hz'),
    "a_timestep_that_is_no_number": (["--timestep=2ms"], '--timestep: "2ms" is not a positive number of seconds'),
    "a_timestep_of_zero": (["--timestep=0"], '--timestep: "0" is not a positive number of seconds'),
    "an_infinite_native_timestep": (["--native-timestep=inf"],
                                    '--native-timestep: "inf" is not a positive number of seconds'),
    "a_setting_without_a_value": (["--set=controller.rate"], "--set controller.rate: has no '='"),
    "a_setting_out_of_range": (["--set=controller.kappa=-1"], 'biomorph:controller: kappa: "-1"'),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_bad_flag_is_one_line_and_exit_code_2(name, bench_controller, hand_path):
    flags, message = CASES[name]
    result = _run(bench_controller, "--model=%s" % hand_path, *flags)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bench_controller: ") and message in lines[0], result.stderr
    assert "BM_" not in result.stdout  # nothing listed, nothing run


@pytest.mark.parametrize("flag", ["--model", "--native"])
def test_a_missing_model_is_named(flag, bench_controller):
    result = _run(bench_controller, flag + "=/nonexistent/hand.xml")
    assert result.returncode == 2
    assert result.stderr.startswith("bench_controller: /nonexistent/hand.xml: ")


def test_a_longer_timestep_runs_with_a_rate_it_allows(bench_controller, hand_path):
    result = _run(bench_controller, "--model=%s" % hand_path, "--timestep=0.004", "--set=controller.rate=250")
    assert result.returncode == 0, result.stderr
    assert "BM_ClosedLoop/0" in result.stdout.split()
