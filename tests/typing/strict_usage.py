"""The Pipeline path as a user's --strict code types it (scripts/check_types.py): no Any, no untyped call."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

import rangefuse as rf

if TYPE_CHECKING:
    from typing_extensions import assert_type

    camera = rf.PinholeCamera.from_fov(1280, 720, 70)
    tracker = rf.Tracker()
    pipeline = rf.Pipeline(camera, rf.Fusion([rf.SizePrior(1.7), rf.DepthMap("median")]), tracker=tracker)
    obs = pipeline.process(detections=np.array([[600.0, 200, 680, 500]]), depth=np.ones((720, 1280)), t=0.0)
    assert_type(obs, rf.Observations)
    assert_type(obs.cov, NDArray[np.float64] | None)
    assert_type(obs.range, NDArray[np.float64])
    assert_type(obs.valid, NDArray[np.bool_])
    assert_type(obs.track_id, NDArray[np.int64])
    assert_type(obs.height, NDArray[np.float64] | None)
    assert_type(rf.plot.annotate(np.zeros((720, 1280, 3), np.uint8), obs, tracker, camera), NDArray[np.uint8])
    axes = rf.plot.bev(obs, hfov=camera.hfov)
    rf.plot.trajectories(tracker.trajectories(), ax=axes)
    assert_type(tracker.update(obs), NDArray[np.int64])
    estimate = tracker.active()[0]
    assert_type(estimate.position, NDArray[np.float64])
    assert_type(estimate.position_cov, NDArray[np.float64])
    assert_type(estimate.xy, NDArray[np.float64])
    assert_type(tracker.finished()[0].t, NDArray[np.float64])
    assert_type(tracker.trajectories(), dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]])
    assert_type(tracker.to_ros(), list[dict[str, object]])
    assert_type(obs.to_ros(), list[dict[str, object]])
    frame = obs.to_pandas()
