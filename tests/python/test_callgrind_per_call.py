"""bench/callgrind_per_call.py's two readers on hand-written callgrind output: the calls to a
function summed over its callers through callgrind's name compression (a name given once, then only
its id), a prefix that names one function and not a longer one, and the inclusive count read from
callgrind_annotate's listing whatever the file part of its name."""

import importlib.util
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("BIOMORPH_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
_spec = importlib.util.spec_from_file_location("callgrind_per_call", SOURCE / "bench" / "callgrind_per_call.py")
per_call = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(per_call)

# main calls foo 3 times and foobar twice; foo calls foobar 4 times; bar is named in a cfn= line
# first (callgrind may name a function where it is first called) and then defined by id only.
CALLGRIND = """\
events: Ir
fn=(1) main
0 10
cfn=(2) foo(int)
calls=3 0
0 300
cfn=(3) foobar(int)
calls=2 0
0 50
cfn=(4) bar(double)
calls=7 0
0 70
fn=(2)
0 100
cfn=(3)
calls=4 0
0 40
fn=(4)
0 70
""".splitlines()

ANNOTATE = """\
--------------------------------------------------------------------------------
Ir
--------------------------------------------------------------------------------
470 (100.0%)  PROGRAM TOTALS

--------------------------------------------------------------------------------
Ir                   file:function
--------------------------------------------------------------------------------
470 (100.0%)  ???:main [/bin/program]
1,234 (50.00%)  ???:foo(int) [/lib/libx.so]
  567 (20.00%)  /src/x.cc:foobar(int) [/lib/libx.so]
   70 ( 5.00%)  /src/y.cc:bar(double) [/lib/libx.so]
"""

CASES = [
    ("a function called from one caller", "foo(", 3, 1234),
    ("a prefix with its parenthesis matches no longer name", "foo(int)", 3, 1234),
    ("calls summed over two callers, the second naming it by id", "foobar(", 6, 567),
    ("a function first named where it is called", "bar(", 7, 70),
    ("a function never called", "baz(", 0, None),
]


@pytest.mark.parametrize("name,prefix,calls,inclusive", CASES, ids=[c[0] for c in CASES])
def test_calls_and_inclusive_counts(name, prefix, calls, inclusive):
    assert per_call.call_counts(CALLGRIND, prefix) == calls
    assert per_call.inclusive_costs(ANNOTATE, prefix) == inclusive


def test_a_command_is_required(capsys):
    with pytest.raises(SystemExit) as exit_info:
        per_call.main(["--function", "foo("])
    assert exit_info.value.code == 2
    assert "no command given" in capsys.readouterr().err


def test_an_existing_keep_file_is_not_replaced(tmp_path, capsys):
    kept = tmp_path / "kept.out"
    kept.write_text("mine")
    with pytest.raises(SystemExit) as exit_info:
        per_call.main(["--function", "foo(", "--keep", str(kept), "--", "true"])
    assert exit_info.value.code == 2
    assert "exists" in capsys.readouterr().err
    assert kept.read_text() == "mine"
