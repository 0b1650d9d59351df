"""The bad-input corpus, run through the command line as a user would.

Each file in ``tests/bad_inputs/`` breaks one rule. Every case is a ``ligsim`` command line
run from that folder through the console script's entry point, in a separate Python process
(``tests/cli_batch.py`` runs one batch of cases per core, so that Python start-up and the JAX
import are paid once per batch). It must end within :data:`TIMEOUT_S` with its exit code,
no traceback, and exactly the first line of stderr given here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

CORPUS = Path(__file__).parent / "bad_inputs"
BATCH = Path(__file__).parent / "cli_batch.py"
#: A bad input must be refused well within this (s); generous for a loaded 2-core machine.
TIMEOUT_S = 60


@dataclass(frozen=True)
class Case:
    """``ligsim ARGS`` (``{out}`` is a fresh output path) -> exit code and stderr line 1."""

    args: tuple[str, ...]
    code: int
    first_line: str


def _check(name: str, rule: str, got: str) -> Case:
    return Case(("model", "check", name), 2, f"ligsim: error: {name}: {rule}; got {got}")


def _run(protocol: str, rule: str, got: str, where: str = "") -> Case:
    label = f"{protocol}: {where}" if where else f"{protocol}: "
    return Case(("run", "hinge-demo", protocol, "--out", "{out}"), 2,
                f"ligsim: error: {label}{rule}; got {got}")


def _fit(name: str, message: str) -> Case:
    return Case(("fit", "knee-tka", "--data", name, "--out", "{out}"), 2,
                f"ligsim: error: {name}: {message}")


def _torque(name: str, code: int, first_line: str) -> Case:
    return Case(("torque", "--input", name), code, first_line)


def _osim(name: str, message: str) -> Case:
    return Case(("model", "import", name), 2, f"ligsim: error: {name}: {message}")


BOMB = ("must expand to at most 200000 values (each use of a YAML alias counts); got more "
        "from the value at line")
LIG = "elements.lig.law.stiffness"

CASES: dict[str, Case] = {
    # --- model files: the YAML itself
    "model alias bomb": Case(("model", "check", "model_alias_bomb.yaml"), 2,
                             f"ligsim: error: model_alias_bomb.yaml: f0: {BOMB} 6"),
    "model alias bomb in metadata": Case(
        ("model", "check", "model_alias_bomb_in_metadata.yaml"), 2,
        f"ligsim: error: model_alias_bomb_in_metadata.yaml: metadata.bomb.f0: {BOMB} 51"),
    "model recursive alias": _check(
        "model_recursive_alias.yaml",
        "metadata.loop.1: must not contain itself (a recursive YAML alias)",
        "an alias at line 47"),
    "model deep nesting": _check("model_deep_nesting.yaml",
                                 "(document): must nest at most 64 levels deep",
                                 "deeper nesting at line 45"),
    "model not UTF-8": _check("model_not_utf8.yaml", "(file): must be a UTF-8 text file",
                              "byte 0xe9 at offset 46"),
    "model binary": _check("model_binary.yaml", "(file): must be a text file",
                           "a NUL byte at offset 8 (binary data)"),
    "model UTF-16": _check("model_utf16.yaml", "(file): must be a text file",
                           "a NUL byte at offset 3 (binary data)"),
    "model empty": _check("model_empty.yaml", "(document): must be a mapping", "None"),
    "model list document": _check("model_list_document.yaml", "(document): must be a mapping",
                                  "[{'name': 'x'}, {'units': {}}]"),
    "model scalar document": _check("model_scalar_document.yaml",
                                    "(document): must be a mapping", "'just a sentence'"),
    "model broken syntax": _check(
        "model_broken_syntax.yaml",
        "(document): must be valid YAML (expected ',' or ']', but got ':' at line 9, column 7)",
        "'joints:'"),
    "model tab indent": _check(
        "model_tab_indent.yaml",
        "(document): must be valid YAML (found character '\\t' that cannot start any token "
        "at line 10, column 1)", "'femur_weld:'"),
    "model two documents": _check(
        "model_two_documents.yaml",
        "(document): must be valid YAML (but found another document at line 47, column 1)",
        "'---'"),
    "model python tag": _check(
        "model_python_tag.yaml",
        "(document): must be valid YAML (could not determine a constructor for the tag "
        "'tag:yaml.org,2002:python/object/apply:os.system' at line 1, column 7)",
        "'name: !!python/object/apply:os.system […'"),
    "model is a directory": _check("model_is_a_directory.yaml", "(file): must be a file",
                                   "a directory"),
    "model missing file": Case(("model", "check", "no_such_model.yaml"), 2,
                               "ligsim: error: no_such_model.yaml: (file): no such file; got "
                               "'no_such_model.yaml'"),
    # --- model files: duplicate names
    "duplicate element": _check("model_duplicate_element.yaml",
                                "elements.lig: keys must be unique; first at line 28",
                                "a second 'lig' at line 35"),
    "duplicate body": _check("model_duplicate_body_list.yaml",
                             "bodies: body names must be unique",
                             "'femur' more than once"),
    "duplicate joint": _check("model_duplicate_joint.yaml",
                              "joints.knee: keys must be unique; first at line 13",
                              "a second 'knee' at line 24"),
    "duplicate coordinate in a joint": _check(
        "model_duplicate_coordinate_in_joint.yaml",
        "joints.knee.coordinates.flexion: keys must be unique; first at line 17",
        "a second 'flexion' at line 24"),
    "duplicate coordinate across joints": _check(
        "model_duplicate_coordinate_across_joints.yaml",
        "joints.knee.coordinates.flexion: coordinate names must be unique; already in joint "
        "femur_weld", "'flexion'"),
    "duplicate load": _check("model_duplicate_load.yaml",
                             "loads.flexion_moment: keys must be unique; first at line 36",
                             "a second 'flexion_moment' at line 37"),
    "duplicate landmark": _check("model_duplicate_landmark.yaml",
                                 "landmarks.patella: keys must be unique; first at line 26",
                                 "a second 'patella' at line 27"),
    "duplicate measure": _check("model_duplicate_measure.yaml",
                                "measures.knee_angle: keys must be unique; first at line 43",
                                "a second 'knee_angle' at line 44"),
    "duplicate bushing": _check("model_duplicate_bushing.yaml",
                                "bushings.b1: keys must be unique; first at line 36",
                                "a second 'b1' at line 37"),
    "duplicate contact": _check("model_duplicate_contact.yaml",
                                "contacts.c: keys must be unique; first at line 45",
                                "a second 'c' at line 50"),
    "duplicate top-level key": _check("model_duplicate_top_level_key.yaml",
                                      "elements: keys must be unique; first at line 27",
                                      "a second 'elements' at line 47"),
    # --- model files: schema and cross-references
    "unknown field": _check("model_unknown_field.yaml", "colour: unknown field", "'red'"),
    "missing units": _check("model_missing_units.yaml", "units: required field is missing",
                            "nothing"),
    "bad unit": _check("model_bad_unit.yaml",
                       "units.length: must be one of 'm', 'mm' or 'cm'", "'inch'"),
    "negative stiffness": _check("model_negative_stiffness.yaml", f"{LIG}: must be >= 0",
                                 "-400.0"),
    "NaN stiffness": _check("model_nan_stiffness.yaml", f"{LIG}: must be finite", "nan"),
    "string stiffness": _check("model_string_stiffness.yaml", f"{LIG}: must be a number",
                               "'stiff'"),
    "huge value": _check("model_huge_value.yaml", f"{LIG}: must be a number",
                         "'" + "9" * 78 + "… (5003 characters)"),
    "many errors": _check("model_many_errors.yaml", "elements.e0.path: must have at least 2 "
                          "items", "[]"),
    "unknown law": _check(
        "model_unknown_law.yaml", "elements.lig.law: unknown law; expected one of "
        "Blankevoort1991, LinearTensionSpring, Thelen2003PassiveMuscle, "
        "Thelen2003PassiveMuscleTendon, Thelen2003PassiveMuscleCompliantTendon, ConstantForce",
        "'Hooke1678'"),
    "law without type": _check(
        "model_missing_law_type.yaml", "elements.lig.law: needs a 'type' naming a law: "
        "Blankevoort1991, LinearTensionSpring, Thelen2003PassiveMuscle, "
        "Thelen2003PassiveMuscleTendon, Thelen2003PassiveMuscleCompliantTendon, ConstantForce",
        "{'stiffness': 400.0, 'eps_l': 0.03}"),
    "unknown body": _check("model_unknown_body.yaml",
                           "elements.lig.path.1.body: must name a body of the model (or "
                           "ground)", "'fibula'"),
    "joint loop": _check("model_joint_loop.yaml",
                         "joints: must form a tree rooted at ground; found a loop through",
                         "'femur'"),
    "zero axis": _check("model_zero_axis.yaml",
                        "joints.knee.coordinates.flexion.axis: must be a nonzero vector",
                        "[0, 0, 0]"),
    "reference pose names no coordinate": _check(
        "model_reference_pose_unknown.yaml", "elements.lig.reference_pose: must name "
        "coordinates", "'extension'"),
    # --- protocol files (through `ligsim run`)
    "protocol alias bomb": Case(("run", "hinge-demo", "protocol_alias_bomb.yaml", "--out",
                                 "{out}"), 2,
                                f"ligsim: error: protocol_alias_bomb.yaml: metadata.f0: {BOMB} 13"),
    "protocol duplicate key": _run("protocol_duplicate_key.yaml",
                                   "keys must be unique; first at line 10",
                                   "a second 'increments' at line 11", "steps.0.increments: "),
    "protocol duplicate condition": _run("protocol_duplicate_condition.yaml",
                                         "keys must be unique; first at line 5",
                                         "a second 'soft' at line 6",
                                         "conditions.stiffness.soft: "),
    "protocol duplicate axis": _run("protocol_duplicate_axis.yaml",
                                    "keys must be unique; first at line 4",
                                    "a second 'stiffness' at line 7", "conditions.stiffness: "),
    "protocol broken syntax": _run(
        "protocol_broken_syntax.yaml", "must be valid YAML (expected ',' or '}', but got "
        "':' at line 10, column 15)", "'increments: 4'", "(document): "),
    "protocol not UTF-8": _run("protocol_not_utf8.yaml", "must be a UTF-8 text file",
                               "byte 0xe9 at offset 8", "(file): "),
    "protocol binary": _run("protocol_binary.yaml", "must be a text file",
                            "a NUL byte at offset 0 (binary data)", "(file): "),
    "protocol deep nesting": _run("protocol_deep_nesting.yaml",
                                  "must nest at most 64 levels deep",
                                  "deeper nesting at line 12", "(document): "),
    "protocol empty": _run("protocol_empty.yaml", "must be a mapping", "None", "(document): "),
    "protocol list document": _run("protocol_list_document.yaml", "must be a mapping",
                                   "[{'name': 'flex'}, {'increments': 3}]", "(document): "),
    "protocol reserved axis": _run(
        "protocol_reserved_axis.yaml", "condition axis names must not be one of the result "
        "dimensions ['actuator', 'channel', 'condition', 'coordinate', 'element', 'frame', "
        "'increment', 'load', 'parameter', 'prescribed', 'sample', 'step']", "'frame'",
        "(document): "),
    "protocol no steps": _run("protocol_no_steps.yaml", "must have at least 1 items", "[]",
                              "steps: "),
    "protocol zero increments": _run("protocol_zero_increments.yaml", "must be >= 1", "0",
                                     "steps.0.increments: "),
    "protocol repeated step": _run("protocol_duplicate_step_names.yaml",
                                   "step names must be unique", "'flex' more than once",
                                   "(document): "),
    "protocol negative limit": _run("protocol_negative_limit.yaml", "must be > 0", "-15",
                                    "steps.0.limit.max: "),
    "protocol unknown load": _run("protocol_unknown_load.yaml",
                                  "must name a load of model hinge-demo (flexion_moment)",
                                  "'extension_moment'", "steps.0.loads.extension_moment: "),
    "protocol unknown limit channel": _run(
        "protocol_unknown_limit_channel.yaml", "must name a coordinate or measure channel "
        "(flexion, tuberosity_height, knee_angle)", "'rotation'", "steps.0.limit.channel: "),
    "protocol unknown parameter": _run(
        "protocol_unknown_parameter.yaml", "must be a numeric parameter of model hinge-demo",
        "'elements.ACL.law.stiffness'", "conditions: parameters.elements.ACL.law.stiffness: "),
    "protocol missing file": Case(("run", "hinge-demo", "no_such_protocol.yaml", "--out",
                                   "{out}"), 2,
                                  "ligsim: error: no_such_protocol.yaml: (file): is neither a "
                                  "file nor a bundled protocol (hinge-demo-sweep, "
                                  "knee-lenhart2015-passive, knee-tka-passive); got "
                                  "'no_such_protocol.yaml'"),
    # --- torque input streams
    "torque empty": _torque("torque_empty.csv", 2,
                            "ligsim: error: line 1: header: must be present; got no input"),
    "torque bad header": _torque("torque_bad_header.csv", 2,
                                 "ligsim: error: line 1: header: must name columns dp_deg, "
                                 "ie_deg, aa_deg; got 'dorsiflexion,inversion,adduction'"),
    "torque header not UTF-8": _torque("torque_not_utf8_header.csv", 2,
                                       "ligsim: error: line 1: header: must be UTF-8 text; "
                                       "got 'dp_deg,ie_deg,aa_deg\\xe9'"),
    "torque binary": _torque("torque_binary.csv", 2,
                             "ligsim: error: line 1: header: must be UTF-8 text; got "
                             "'\\x00\\x00\\x00\\x01\\xff\\xfe'"),
    "torque bad rows": _torque("torque_bad_rows.csv", 1,
                               "ligsim torque: line 3: row: must have 3 comma-separated fields "
                               "like the header; got '1,2'"),
    "torque out of range": _torque("torque_out_of_range.csv", 1,
                                   "ligsim torque: line 2: dp_deg: must be a finite angle in "
                                   "the model's range [-60, 50] deg; got '400'"),
    "torque bad byte in a row": _torque("torque_bad_byte_row.csv", 1,
                                        "ligsim torque: line 3: row: must be UTF-8 text; got "
                                        "'\\xff1,0,0'"),
    "torque NaN": _torque("torque_nan_row.csv", 1,
                          "ligsim torque: line 2: dp_deg: must be a finite angle in the "
                          "model's range [-60, 50] deg; got 'nan'"),
    "torque missing file": _torque("no_such.csv", 2,
                                   "ligsim: error: --input no_such.csv: (file): no such file; "
                                   "got no_such.csv"),
    "torque a directory": _torque("model_is_a_directory.yaml", 2,
                                  "ligsim: error: --input model_is_a_directory.yaml: (file): "
                                  "must be a file; got a directory"),
    "torque model without ankle coordinates": Case(
        ("torque", "--model", "hinge-demo", "--input", "torque_bad_rows.csv"), 2,
        "ligsim: error: --model: must have the coordinates dp, ie, aa of a 3-DOF ankle; got "
        "'hinge-demo' with flexion"),
    "torque knee angle out of range": Case(
        ("torque", "--knee-deg", "150", "--input", "torque_bad_rows.csv"), 2,
        "ligsim: error: --knee-deg: must be a knee flexion angle in [-10, 120] deg (Gait2392 "
        "knee range); got 150.0"),
    "torque scaling without subject": Case(
        ("torque", "--scaling", "S1", "--input", "torque_bad_rows.csv"), 2,
        "ligsim: error: --scaling S1: needs --height-cm, --mass-kg and --sex"),
    # --- measured squats for `ligsim fit`
    "fit empty": _fit("fit_empty.csv", "header: must be a line of column names; got an empty "
                      "file"),
    "fit comments only": _fit("fit_comments_only.csv", "header: must be a line of column "
                              "names; got an empty file"),
    "fit header only": _fit("fit_header_only.csv", "rows: must hold at least one frame; got "
                            "none"),
    "fit ragged": _fit("fit_ragged.csv", "row 2: must have 7 comma-separated fields like the "
                       "header; got 6 fields"),
    "fit missing columns": _fit("fit_missing_columns.csv", "columns: must include "
                                "flexion_deg, vv_deg, ie_deg, ap_mm, ml_mm, is_mm, synthetic; "
                                "missing ['ie_deg', 'ap_mm', 'ml_mm', 'is_mm', 'synthetic']"),
    "fit not UTF-8": _fit("fit_not_utf8.csv", "(file): must be a UTF-8 text file; got byte "
                          "0xe4 at offset 87"),
    "fit binary": _fit("fit_binary.csv", "(file): must be a text file; got a NUL byte at "
                       "offset 5 (binary data)"),
    "fit NaN": _fit("fit_nan.csv", "ie_deg: must be a finite number; got 'nan' (row 2)"),
    "fit flexion out of range": _fit("fit_flexion_range.csv", "flexion_deg: must be within "
                                     "the simulator's squat range 35-110 deg; got 20 (row 1)"),
    "fit flexion decreasing": _fit("fit_flexion_decreasing.csv", "flexion_deg: must increase "
                                   "from row to row; got 40 after 50 (row 2)"),
    "fit mixed synthetic": _fit("fit_mixed_synthetic.csv", "synthetic: must be one value for "
                                "the file, true or false; got ['false', 'true']"),
    "fit duplicate columns": _fit("fit_duplicate_columns.csv", "header: column names must be "
                                  "unique; got 'ie_deg'"),
    "fit unknown ligament": Case(("fit", "knee-tka", "--data", "fit_nan.csv", "--out", "{out}",
                                  "--ligaments", "MCL,ACL"), 2,
                                 "ligsim: error: --ligaments: must name ligaments among MCL, "
                                 "LCL, MPFL, LPFL, PL; got 'MCL,ACL'"),
    # --- OpenSim files
    "osim slack not a number": _osim("osim_slack_not_a_number.osim",
                                     "Blankevoort1991Ligament[MCLd1]/slack_length: must be a "
                                     "number; got 'abc'"),
    "osim location of two numbers": _osim("osim_location_two_numbers.osim",
                                          "PathPoint[MCLd1-P1]/location: must be 3 numbers; "
                                          "got '0.1 0.2'"),
    "osim infinite stiffness": _osim("osim_stiffness_infinite.osim",
                                     "Blankevoort1991Ligament[MCLd1]/linear_stiffness: must "
                                     "be finite; got 'inf'"),
    "osim not XML": _osim("osim_not_xml.osim", "(document): is not a readable .osim file; got "
                          "syntax error: line 1, column 0"),
    "osim truncated": _osim("osim_truncated.osim", "(document): is not a readable .osim file; "
                            "got unclosed token: line 1453, column 6"),
    "osim external entity": _osim("osim_external_entity.osim", "(document): is not a readable "
                                  ".osim file; got undefined entity &x;: line 3, column 49"),
    "osim entity bomb": _osim("osim_entity_bomb.osim", "(document): is not a readable .osim "
                              "file; got limit on input amplification factor (from DTD and "
                              "entities) breached: line 13, column 33"),
    "osim OpenSim 3": _osim("osim_opensim3.osim", "(document): OpenSim 3 format; open and "
                            "re-save it in OpenSim 4 first"),
    "osim without a model": _osim("osim_no_model.osim", "(document): needs an "
                                  "OpenSimDocument/Model element"),
    "osim missing file": _osim("no_such.osim", "(file): no such file; got no_such.osim"),
    # --- outputs and options
    "out below a file": Case(("run", "hinge-demo", "hinge-demo-sweep", "--out",
                              "plain_file.txt/results"), 4,
                             "ligsim: error: plain_file.txt/results: cannot write here "
                             "(plain_file.txt is a file, not a folder)"),
    "out is a file": Case(("run", "hinge-demo", "hinge-demo-sweep", "--out", "plain_file.txt"),
                          4, "ligsim: error: plain_file.txt: exists and is not a folder; "
                          "choose another --out"),
    "out is a user folder": Case(("run", "hinge-demo", "hinge-demo-sweep", "--out",
                                  "model_is_a_directory.yaml", "--force"), 4,
                                 "ligsim: error: model_is_a_directory.yaml: exists, is not "
                                 "empty and was not written by ligsim (no .ligsim-output.json);"
                                 " choose another --out (--force never replaces it)"),
    "export over a file": Case(("model", "export", "hinge-demo", "--out", "plain_file.txt"), 4,
                               "ligsim: error: plain_file.txt: exists; pass --force to replace "
                               "it"),
    "import over a file": Case(("model", "import", "osim_no_model.osim", "--out",
                                "plain_file.txt"), 4,
                               "ligsim: error: plain_file.txt: exists; pass --force to replace "
                               "it"),
    "torque output over a file": Case(("torque", "--input", "torque_bad_rows.csv", "--output",
                                       "plain_file.txt"), 4,
                                      "ligsim: error: plain_file.txt: exists; pass --force to "
                                      "replace it"),
    "unknown study": Case(("reproduce", "knee", "--out", "{out}"), 2,
                          "ligsim: error: reproduce: study: must be one of ankle-ser, "
                          "ankle-ser-sobol, ankle-torque, knee-tka, knee-tka-sobol or all; "
                          "got 'knee'"),
    "unknown bundled model": Case(("run", "no-such-model", "hinge-demo-sweep", "--out",
                                   "{out}"), 2,
                                  "ligsim: error: no-such-model: (name): is neither a file nor "
                                  "a bundled model (ankle-robot-3dof, ankle-ser, hinge-demo, "
                                  "knee-lenhart2015, knee-tka-balanced, knee-tka-lax); got "
                                  "'no-such-model'"),
}


def _execute(batch: list[tuple[Case, Path]]) -> list[subprocess.CompletedProcess]:
    """Run a batch of cases in one ``python`` process from the corpus folder."""
    argv = [[a.replace("{out}", str(out)) for a in case.args] for case, out in batch]
    env = {**os.environ, "COLUMNS": "200"}
    done = subprocess.run([sys.executable, str(BATCH), str(TIMEOUT_S)], cwd=CORPUS, env=env,
                          input=json.dumps(argv), capture_output=True, text=True,
                          timeout=TIMEOUT_S * len(batch), errors="backslashreplace")
    assert done.returncode == 0, done.stderr
    return [subprocess.CompletedProcess(args, r["code"], "", r["stderr"])
            for args, r in zip(argv, json.loads(done.stdout), strict=True)]


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict[str, subprocess.CompletedProcess]:
    """Every case, in one batch process per core (start-up and JAX import once per batch)."""
    root = tmp_path_factory.mktemp("bad_input_outputs")
    cases = [(case, root / f"out{i}") for i, case in enumerate(CASES.values())]
    workers = os.cpu_count() or 2
    with ThreadPoolExecutor(max_workers=workers) as pool:
        batches = list(pool.map(_execute, [cases[i::workers] for i in range(workers)]))
    results = [None] * len(cases)
    for i, batch in enumerate(batches):
        results[i::workers] = batch
    return dict(zip(CASES, results, strict=True))


def test_corpus_has_at_least_60_files():
    assert len([p for p in CORPUS.iterdir() if p.name != "model_is_a_directory.yaml"]) >= 60


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_gets_one_clear_line(name, outcomes):
    case, done = CASES[name], outcomes[name]
    assert "Traceback" not in done.stderr
    assert done.stderr.splitlines()[0] == case.first_line
    assert done.returncode == case.code
