from __future__ import annotations

from pathlib import Path

import pytest

from onedemo.errors import VisionError
from onedemo.vision.markers import MarkerMap, load_markers


def test_markers_file_gives_header_and_offsets(markers: MarkerMap) -> None:
    assert [n.name for n in markers.header.nodes] == ["gripper", "yellow", "red", "green", "spot_1", "spot_2", "spot_3"]
    assert markers.dictionary == "DICT_4X4_50"
    assert markers.markers[0].length_m == 0.05
    assert markers.markers[1].length_m == 0.04
    assert markers.markers[1].obj == "yellow"
    assert markers.markers[1].marker2object.position == (0.0, 0.0, 0.025)
    assert set(markers.header.fixed_poses) == {"spot_1", "spot_2", "spot_3"}


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "markers.yaml"
    path.write_text(text, encoding="utf-8")
    return path


GRIPPER = "objects:\n  - name: g\n    class: gripper\n    markers: [{id: 0, length: 0.04}]\n"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("dictionary: DICT_9X9\n" + GRIPPER, r"markers.yaml:1: field 'dictionary': expected one of DICT_4X4_50"),
        ("objects: []\n", r"markers.yaml:1: field 'objects': expected a non-empty list"),
        (
            GRIPPER + "  - name: c\n    class: cube\n    size: [0.05, 0.05]\n",
            r"markers.yaml:7: field 'objects\[1\].size': expected a list of 3 numbers",
        ),
        (
            GRIPPER + "  - name: c\n    class: cube\n    size: [0.05, 0.05, 0.05]\n",
            r"markers.yaml:5: field 'objects\[1\].markers': expected markers or a fixed 'pose' for object 'c'",
        ),
        (
            GRIPPER + "  - name: c\n    class: cube\n    size: [1, 1, 1]\n    markers: [{id: 0, length: 0.04}]\n",
            r"markers.yaml:8: field 'objects\[1\].markers\[0\].id': expected each marker id once, found 0 on 'g' too",
        ),
        (
            "objects:\n  - name: g\n    class: gripper\n    markers: [{id: 0}]\n",
            r"field 'objects\[0\].markers\[0\].length': expected a positive number, found nothing",
        ),
        (
            "objects:\n  - {name: s, class: spot, size: [1, 1, 0], pose: [0, 0, 0, 0, 0, 0, 1]}\n",
            r"markers.yaml:1: field 'objects': expected exactly one object of class 'gripper', found 0",
        ),
    ],
)
def test_bad_markers_files_name_line_and_field(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(VisionError, match=match):
        load_markers(_write(tmp_path, text))
