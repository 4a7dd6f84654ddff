"""Bad scenes through nbv.Scene.from_json: a ValueError with the CLI's message, never a
crash of the interpreter.

The repository bundles no bad-input scene files as such; the bad inputs here are (1)
the bundled demo scene broken one field at a time, with the message `nbv check` prints
for each, and (2) the fuzz campaign's committed scene corpus (fuzz/corpus/scene), whose
inputs are mostly malformed.
"""

import copy
import json
import subprocess

import pytest

import nbv
from conftest import REPO

DEMO = json.loads((REPO / "examples" / "scenes" / "demo.json").read_text())


def broken(path, value):
    doc = copy.deepcopy(DEMO)
    *parents, last = path
    node = doc
    for key in parents:
        node = node[key]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return json.dumps(doc)


DELETE = object()

BAD = [
    (("camera", "intrinsics", "fx"), -600.0, "camera.intrinsics.fx: must be positive, got -600"),
    (("camera", "pixel_sigma"), 0.0, "camera.pixel_sigma: "),
    (("camera", "near"), float("nan"), "camera.near: expected value at line 1"),  # NaN is not JSON
    (("object", "covariance", 0, 0), -1.0, "object.covariance: "),
    (("object", "points"), [], "object.points: "),
    (("object", "pose", "quaternion", "w"), 3.0, "object.pose.quaternion: "),
    (("candidates", 3, "id"), "v000", "candidates[3].id: "),
    (("candidates", 0, "pose", "translation"), [0.0, 0.0], "candidates[0].pose.translation: "),
    (("lambda",), -1.0, "lambda: must be non-negative, got -1"),
    (("version",), 3, "version: unsupported version 3"),
    (("camera",), DELETE, ""),
    (("unknown_field",), 1, ""),
]


@pytest.mark.parametrize("path, value, prefix", BAD, ids=lambda x: str(x)[:40])
def test_broken_scenes_raise_value_error_with_the_cli_message(path, value, prefix, nbv_bin):
    text = broken(path, value)
    with pytest.raises(ValueError) as err:
        nbv.Scene.from_json(text).check()
    message = str(err.value)
    assert message.startswith(prefix), message
    cli = subprocess.run([str(nbv_bin), "check", "-"], input=text, capture_output=True, text=True)
    assert cli.returncode == 1
    assert cli.stderr.strip() == f"nbv: error: <stdin>: {message}"


CORPUS = sorted((REPO / "fuzz" / "corpus" / "scene").glob("*"))


def test_the_fuzz_corpus_never_crashes():
    assert len(CORPUS) > 100
    rejected = 0
    for path in CORPUS:
        text = path.read_bytes().decode("utf-8", errors="replace")
        try:
            scene = nbv.Scene.from_json(text)
            scene.check()
            scene.rank(threads=1)
        except ValueError:
            rejected += 1
    # Almost all of the minimised corpus is malformed.
    assert rejected > len(CORPUS) // 2
