import pickle

import pytest

from onedemo.frozen import FrozenMap
from onedemo.scene.cells import paper_cell


def test_a_frozen_map_reads_like_the_dict_it_copied_and_cannot_be_written() -> None:
    source = {"a": 1, "b": 2}
    frozen = FrozenMap(source)
    source["c"] = 3
    assert dict(frozen) == {"a": 1, "b": 2}
    assert frozen == {"a": 1, "b": 2}
    with pytest.raises(TypeError):
        frozen["c"] = 3  # type: ignore[index]


def test_values_holding_frozen_maps_survive_a_pickle_round_trip() -> None:
    header, _ = paper_cell()
    again = pickle.loads(pickle.dumps(header))
    assert again == header
    assert dict(again.fixed_poses) == dict(header.fixed_poses)
