from pathlib import Path

import numpy as np
import pytest

from onedemo.demo.log import read_log, write_log
from onedemo.demo.segment import Segment, network_at, run_network, segments, segments_of_file, split_at_gripper
from onedemo.demo.synthetic import KinematicTeacher, Noise, random_actions, random_cell
from onedemo.scene.model import Observation
from onedemo.scene.network import SemanticNetwork


def same_network(a: SemanticNetwork, b: SemanticNetwork) -> bool:
    return (a.t_s, a.poses, a.nodes, a.gripper_closed, a.facts) == (b.t_s, b.poses, b.nodes, b.gripper_closed, b.facts)


def same_segment(a: Segment, b: Segment) -> bool:
    fields = ("index", "source", "log_sha256", "t_start_s", "t_stop_s", "waypoints", "closed_at_start", "line")
    return (
        all(getattr(a, f) == getattr(b, f) for f in fields)
        and same_network(a.before, b.before)
        and same_network(a.after, b.after)
        and len(a.pieces) == len(b.pieces)
        and all(same_segment(p, q) for p, q in zip(a.pieces, b.pieces, strict=True))
    )


def whole_log_segments(path: Path, split: bool) -> list[Segment]:
    """The segments as they were cut before the one-pass reader: every network of the log kept."""
    log = read_log(path)
    after_frame = dict(run_network(log))
    timeline = [(log.records[i].t_s, network) for i, network in after_frame.items()]
    out = []
    for segment in segments(log):
        parts = split_at_gripper(segment, timeline)
        out.append(parts if split else [segment])
    return [p for parts in out for p in parts]


def noisy_log(tmp_path: Path, seed: int) -> Path:
    rng = np.random.default_rng(seed)
    header, poses = random_cell(rng, 3, 5)
    teacher = KinematicTeacher(header, poses, noise=Noise(drop=0.3), rng=rng)
    first = next(n.name for n in header.nodes if n.kind == "object")
    teacher.pick_and_place(first, "spot_5")  # a non-atomic segment: pieces, and cuts for --split
    random_actions(teacher, rng, 3)
    path = tmp_path / f"noisy{seed}.jsonl"
    write_log(path, header, teacher.records)
    return path


@pytest.mark.parametrize("split", [False, True])
def test_one_pass_segmentation_equals_segmenting_the_whole_log(tmp_path: Path, paper_log: Path, split: bool) -> None:
    for path in (paper_log, noisy_log(tmp_path, 1), noisy_log(tmp_path, 2)):
        streamed = segments_of_file(path, split=split)
        whole = segments(read_log(path), split=split)
        assert len(streamed) == len(whole)
        assert all(same_segment(a, b) for a, b in zip(streamed, whole, strict=True))


def test_pieces_and_split_cuts_are_the_networks_at_the_cut_instants(tmp_path: Path) -> None:
    path = noisy_log(tmp_path, 3)
    streamed = segments_of_file(path, split=True)
    reference = whole_log_segments(path, split=True)
    assert len(streamed) == len(reference) > 4
    for a, b in zip(streamed, reference, strict=True):
        assert same_network(a.before, b.before) and same_network(a.after, b.after)
        assert (a.t_start_s, a.t_stop_s, a.waypoints) == (b.t_start_s, b.t_stop_s, b.waypoints)


def test_network_at_is_the_network_after_the_latest_frame_at_or_before(paper_log: Path) -> None:
    log = read_log(paper_log)
    frames = [r for r in log.records if isinstance(r, Observation)]
    chosen = network_at(log, frames[40].t_s + 1e-9)
    assert chosen.t_s == frames[40].t_s
    assert network_at(log, -1.0).t_s == frames[0].t_s
