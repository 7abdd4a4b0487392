"""How much do a real detector's boxes jitter? The measurement behind box_sigma's default.

Runs OpenCV's HOG people detector (rangefuse's default for ``rangefuse video``)
on OpenCV's vtest.avi, links detections of consecutive frames into tracklets
(IoU > 0.5), and for each edge of each box measures its residual from a line
fitted over the 5 frames around it (scaled by sqrt(5/4): the centre's leverage
in a 5-point line fit is 1/5). People walk smoothly over 5 frames, so the
residual is the detector's jitter. Prints the per-edge SD and robust sigma
(1.4826 MAD) by box height, as pixels and as a fraction of the height.

    python examples/box_noise.py [--frames 400]

Measured (400 frames, 53 tracklets, 2668 edge residuals, boxes 128-390 px):
per-edge SD 2.5-4.7 px, 0.018-0.028 of the box height; robust sigma
2.3-3.3 px, 0.017-0.022. Hence box_sigma = 0.02 with pixel_sigma = 1 px:
hypot(1, 0.02 h) is 2.9 px on a 140 px box.
"""

from __future__ import annotations

import argparse

import numpy as np

import rangefuse as rf
from rangefuse.video import HogPeopleDetector

WINDOW = 5


def detect(frames: int) -> list[np.ndarray]:
    import cv2

    capture = cv2.VideoCapture(rf.datasets.opencv_sample("vtest.avi"))
    detector, out = HogPeopleDetector(), []
    for _ in range(frames):
        ok, frame = capture.read()
        if not ok:
            break
        out.append(rf.Detections.coerce(detector(frame)).xyxy)
    return out


def tracklets(frames: list[np.ndarray]) -> list[list[tuple[int, np.ndarray]]]:
    """Greedy links of each box to the best-overlapping box of the next frame (IoU > 0.5)."""
    done: list[list[tuple[int, np.ndarray]]] = []
    live: list[list[tuple[int, np.ndarray]]] = []
    for k, boxes in enumerate(frames):
        following, used = [], set()
        for track in live:
            if len(boxes):
                overlap = np.asarray(rf.iou(track[-1][1][None], boxes)).reshape(-1)
                j = int(np.argmax(overlap))
                if overlap[j] > 0.5 and j not in used:
                    used.add(j)
                    track.append((k, boxes[j]))
                    following.append(track)
                    continue
            done.append(track)
        following += [[(k, boxes[j])] for j in range(len(boxes)) if j not in used]
        live = following
    return done + live


def edge_residuals(tracks) -> tuple[np.ndarray, np.ndarray]:
    """(residual px, box height px) of every edge against a line over the WINDOW frames around it."""
    residuals, heights = [], []
    half = WINDOW // 2
    for track in tracks:
        frames = np.array([k for k, _ in track])
        boxes = np.array([b for _, b in track])
        for i in range(half, len(track) - half):
            window = slice(i - half, i + half + 1)
            if frames[window][-1] - frames[window][0] != WINDOW - 1:
                continue  # a gap: not consecutive frames
            t = frames[window] - frames[i]
            for edge in range(4):
                line = np.polyfit(t, boxes[window, edge], 1)
                residuals.append(boxes[i, edge] - np.polyval(line, 0))
                heights.append(boxes[i, 3] - boxes[i, 1])
    return np.array(residuals) * np.sqrt(WINDOW / (WINDOW - 1)), np.array(heights)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=400)
    frames = detect(parser.parse_args().frames)
    tracks = tracklets(frames)
    residuals, heights = edge_residuals(tracks)
    print(f"{len(frames)} frames, {sum(len(t) >= WINDOW for t in tracks)} tracklets, {len(residuals)} edge residuals")
    edges = np.percentile(heights, np.linspace(0, 100, 6))
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (heights >= lo) & (heights <= hi)
        sd, h = residuals[m].std(), np.median(heights[m])
        robust = 1.4826 * np.median(np.abs(residuals[m] - np.median(residuals[m])))
        spread = f"SD {sd:4.2f} px ({sd / h:.3f} h), robust {robust:4.2f} px ({robust / h:.3f} h)"
        print(f"boxes {lo:4.0f}-{hi:4.0f} px: {spread}")


if __name__ == "__main__":
    main()
