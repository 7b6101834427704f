"""Recording a demonstration from camera frames: detect, locate, filter, merge the buttons, build the log.

The pipeline of ``onedemo record`` (issue 6, the paper's section 4 set-up: a 1280x720 camera locating tagged
parts). For each frame, the :class:`~onedemo.vision.detect.MarkerDetector` finds the tags and their poses, and
:func:`~onedemo.vision.detect.locate` maps them to object poses in the world through the markers' offsets and the
camera's extrinsics. When the recording is complete, each object's track goes through the outlier filter of
:mod:`onedemo.vision.tracks`; the surviving poses become the frames of a demonstration log, interleaved with the
button presses and gripper state of an :class:`~onedemo.demo.events.EventScript` (from an events file, or the
keys pressed live). Objects not seen in a frame are left out of it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from onedemo.demo.events import EventScript, merge
from onedemo.demo.log_codec import Record
from onedemo.errors import VisionError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.jsonfile import JsonValue
from onedemo.scene.model import Header, Observation
from onedemo.vision.camera import Camera
from onedemo.vision.detect import MarkerDetector, locate
from onedemo.vision.markers import MarkerMap
from onedemo.vision.tracks import FilterSettings, Sample, TrackReport, filter_track


@dataclass(frozen=True)
class Sightings:
    """Raw per-frame observations: the frame times and every object's samples."""

    times: tuple[float, ...]
    tracks: dict[str, list[Sample]] = field(default_factory=dict)


@dataclass(frozen=True)
class RecordingReport:
    """What a recording produced: the log's header and records, and the filter's counts per object."""

    header: Header
    records: tuple[Record, ...]
    tracks: FrozenMap[str, TrackReport]

    @property
    def frames(self) -> int:
        """Number of frames written."""
        return sum(1 for r in self.records if isinstance(r, Observation))


def camera2world_of(camera: Camera, where: str) -> Pose:
    """The camera's extrinsics, or an error telling the user to calibrate them."""
    if camera.camera2world is None:
        raise VisionError(
            where, 0, "field 'camera2world': expected the extrinsics (run onedemo calibrate --table), found none"
        )
    return camera.camera2world


def detect_objects(frames: Iterable[tuple[float, NDArray[np.uint8]]], camera: Camera, markers: MarkerMap) -> Sightings:
    """Detects and locates the tagged objects in every frame."""
    detector = MarkerDetector(markers, camera)
    camera2world = camera2world_of(camera, "camera.yaml")
    times: list[float] = []
    tracks: dict[str, list[Sample]] = {}
    for t_s, image in frames:
        times.append(t_s)
        for name, sighting in locate(detector.detect(image), markers, camera2world, camera).items():
            tracks.setdefault(name, []).append(Sample(t_s, sighting.object2world, sighting.reprojection_px))
    return Sightings(tuple(times), tracks)


def build_log(
    sightings: Sightings,
    markers: MarkerMap,
    script: EventScript,
    settings: FilterSettings,
    meta: Mapping[str, JsonValue] | None = None,
) -> RecordingReport:
    """Filters the tracks and builds the log's header and records."""
    by_time: dict[float, dict[str, Pose]] = {t: {} for t in sightings.times}
    reports: dict[str, TrackReport] = {}
    for name in sorted(sightings.tracks):
        kept, reports[name] = filter_track(sightings.tracks[name], settings)
        for sample in kept:
            by_time[sample.t_s][name] = sample.pose
    frames = [(t, by_time[t]) for t in sightings.times]
    records = merge(frames, script)
    header = markers.header
    header = Header(header.table_z, header.nodes, header.fixed_poses, header.robot, FrozenMap(meta or {}))
    return RecordingReport(header, tuple(records), FrozenMap(reports))
