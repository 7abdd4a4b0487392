"""The ``rangefuse`` command (also ``python -m rangefuse``)."""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
from collections.abc import Sequence

from . import __version__


def _demo(args: argparse.Namespace) -> int:
    from . import demo

    result = demo.run()
    tour = demo.tour()
    print(demo.format_table(result))
    print(demo.format_tour(tour))
    try:
        written = demo.write_outputs(result, args.out, tour)
    except OSError as error:
        print(f"rangefuse demo: cannot write to --out {args.out!r}: {error.strerror}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    if len(written) == 1:
        print("bev.png skipped: pip install matplotlib (or '.[plot]' in rangefuse's clone)")
    return 0


def _video(args: argparse.Namespace) -> int:
    from . import video

    try:
        result = video.run(args.path, frames=args.frames, hfov_deg=args.hfov_deg, person_height=args.person_height,
                           detector=args.detector, progress=not args.quiet, camera_file=args.camera,
                           mount_height=args.mount_height, pitch_deg=args.pitch_deg,
                           annotate=args.annotate, max_range=args.max_range)  # fmt: skip
        written = video.write_outputs(result, args.out)
    except (FileNotFoundError, ValueError, RuntimeError, ImportError) as error:
        print(f"rangefuse video: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"rangefuse video: {error.strerror or error}", file=sys.stderr)
        return 2
    print(video.summary(result))
    for warning in result.warnings:
        print(f"rangefuse video: warning: {warning}", file=sys.stderr)
    for path in written:
        print(f"wrote {path}")
    return 0


def _bag(args: argparse.Namespace) -> int:
    from . import bag
    from .ros2 import make_ranger
    from .video import load_detector

    try:
        topics = dict(_role_topic(text) for text in args.topic)
        detector = load_detector(args.detector) if args.detector else None  # None: the bag's detections
        ranger = make_ranger(args.ranger, args.real_height)
        out = pathlib.Path(args.out)
        csv_rows = None

        def run(tracks):
            nonlocal csv_rows
            csv_rows = bag.CsvRows(out)
            return bag.run(args.path, detector, ranger, topics, tracks=tracks, progress=not args.quiet,
                           slop=args.slop, on_rows=csv_rows)  # fmt: skip

        try:
            rows, runner, summary = _bag_to(out, run)
            csv_rows.finish()
        finally:
            if csv_rows is not None:
                csv_rows.close()
    except (FileNotFoundError, ValueError, ImportError) as error:
        print(f"rangefuse bag: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"rangefuse bag: {error.strerror or error}", file=sys.stderr)
        return 2
    shown = 10
    for index, topic, reason in summary.bad[:shown]:
        print(f"rangefuse bag: message {index} on {topic} refused: {reason}", file=sys.stderr)
    if len(summary.bad) > shown:
        print(f"rangefuse bag: ... and {len(summary.bad) - shown} more bad messages", file=sys.stderr)
    print(summary.line())
    print(f"{len(rows)} observations, {len(runner.tracker.trajectories())} tracks; wrote {csv_rows.path} and the "
          f"tracks' messages to {out / 'tracks'}")  # fmt: skip
    if summary.damaged:
        print(f"rangefuse bag: {summary.damaged}", file=sys.stderr)
        return 2
    return 0


def _bag_to(out: pathlib.Path, run):
    """run(tracks) with a new rosbag2 out/tracks; an error leaves none behind."""
    from . import bag

    tracks = out / "tracks"
    if tracks.exists():
        raise ValueError(f"{str(tracks)!r} exists: remove it or choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    try:
        with bag.TrackBag(tracks) as writer:
            return run(writer)
    except BaseException:
        shutil.rmtree(tracks, ignore_errors=True)
        raise


def _batch(args: argparse.Namespace) -> int:
    import numpy as np

    from . import batch

    out = pathlib.Path(args.out)
    options = {"frames": args.frames, "hfov_deg": args.hfov_deg, "detector": args.detector}
    jobs = [batch.VideoJob(path, str(out / pathlib.Path(path).stem), options) for path in args.videos]
    jobs += [batch.SyntheticJob(seed, frames=args.frames or 100) for seed in range(args.synthetic)]
    if not jobs:
        print("rangefuse batch: give videos, or --synthetic N sequences", file=sys.stderr)
        return 2
    try:
        results, seconds = batch.run(jobs, workers=args.workers, scheduler=args.scheduler)
    except (ImportError, ValueError, OSError) as error:
        print(f"rangefuse batch: {error}", file=sys.stderr)
        return 2
    for result in results:
        state = f"error: {result.error}" if result.error else f"{result.frames} frames, {result.tracks} tracks"
        print(f"{result.name}: {state} ({result.seconds:.2f} s)")
    where = args.scheduler or f"{args.workers if args.workers is not None else 'one per core'} worker processes"
    print(f"{len(jobs)} sequences in {seconds:.2f} s on {where}")
    if args.serial and (args.workers != 0 or args.scheduler):
        serial, serial_seconds = batch.run(jobs, workers=0)
        same = all(np.array_equal(a.rows, b.rows, equal_nan=True) for a, b in zip(results, serial))
        print(f"serial: {serial_seconds:.2f} s; speed-up {serial_seconds / seconds:.2f}x; the same rows: {same}")
        if not same:
            return 1
    return 1 if any(result.error for result in results) else 0


def _role_topic(text: str) -> tuple[str, str]:
    from .bag import TOPICS

    role, _, topic = text.partition("=")
    if role not in TOPICS or not topic:
        raise ValueError(f"--topic must be ROLE=NAME with ROLE one of {', '.join(TOPICS)}, got {text!r}")
    return role, topic


def _at_least_zero(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value >= 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0, got {text}")
    return value


def _positive(kind, upper=None):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not value > 0 or (upper is not None and not value < upper):
            bound = f" and < {upper}" if upper is not None else ""
            raise argparse.ArgumentTypeError(f"must be > 0{bound}, got {text}")
        return value

    return parse


def _degrees(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not -90 < value < 90:
        raise argparse.ArgumentTypeError(f"must be between -90 and 90 degrees, got {text}")
    return value


class OneLineParser(argparse.ArgumentParser):
    """Bad arguments get one line on stderr and exit status 2, not the usage text."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="rangefuse", description=__doc__)
    parser.add_argument("--version", action="version", version=f"rangefuse {__version__}")
    parser.add_argument("--includes", action="store_true", help="print -I for the C++ headers (alone)")
    parser.add_argument("--cmakedir", action="store_true", help="print the CMake package directory (alone)")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="range and locate people in a built-in synthetic scene")
    demo.add_argument("--out", default="rangefuse-demo", help="output folder (default: %(default)s)")
    demo.set_defaults(run=_demo)
    video = commands.add_parser("video", help="range, track and smooth the people in a video (OpenCV's HOG detector)")
    video.add_argument("path", help="video file, e.g. OpenCV's vtest.avi (apt-get install opencv-doc)")
    video.add_argument("--frames", type=_positive(int), default=None, help="process only the first N frames")
    video.add_argument("--hfov-deg", type=_positive(float, 180.0), default=60.0,
                       help="horizontal field of view in degrees (default: %(default)s)")  # fmt: skip
    video.add_argument("--person-height", type=_positive(float), default=1.7, help="metres (default: %(default)s)")
    video.add_argument("--detector", default="hog", help="'hog' (default) or module:factory")
    video.add_argument("--camera", default=None, metavar="FILE",
                       help="calibration: an OpenCV FileStorage YAML/JSON (camera_matrix, distortion_coefficients) "
                            "or a ROS camera_info YAML; default: an ideal pinhole of --hfov-deg")  # fmt: skip
    video.add_argument(
        "--mount-height",
        type=_positive(float),
        default=None,
        metavar="M",
        help="camera height above the ground in metres: range by the ground plane (GroundPlane)",
    )
    video.add_argument("--pitch-deg", type=_degrees, default=None, metavar="DEG",
                       help="camera pitch in degrees, positive looking down (sets the mount)")  # fmt: skip
    video.add_argument(
        "--annotate",
        default=None,
        metavar="FILE",
        help="also write the video with boxes, track ids and ranges drawn (rf.plot.annotate): .mp4 (H.264 where "
        "OpenCV has it, else mp4v, said so) or .avi (MJPG)",
    )
    video.add_argument(
        "--max-range",
        type=_positive(float),
        default=100.0,
        metavar="M",
        help="with --mount-height: ground points farther than this are dropped (default: %(default)s)",
    )
    video.add_argument("--out", default="rangefuse-video", help="output folder (default: %(default)s)")
    video.add_argument("--quiet", action="store_true", help="no progress bar")
    video.set_defaults(run=_video)
    bag = commands.add_parser("bag", help="the ROS 2 node's pipeline, offline, on a rosbag2 or ROS 1 bag")
    bag.add_argument("path", help="a rosbag2 folder or a ROS 1 .bag (read with rosbags)")
    bag.add_argument("--detector", default=None,
                     help="module:factory returning image -> boxes (default: read the bag's vision_msgs/"
                          "Detection2DArray messages on the detections topic)")  # fmt: skip
    bag.add_argument("--ranger", default="size_prior", choices=("size_prior", "depth_map", "fusion", "lidar"))
    bag.add_argument("--real-height", type=_positive(float), default=1.7, help="metres (default: %(default)s)")
    bag.add_argument("--topic", action="append", default=[], metavar="ROLE=NAME",
                     help="a topic's name for camera_info, image, depth, scan, odom or detections (defaults: "
                          "/camera_info, /image, /depth, /scan, /odom, /detections)")  # fmt: skip
    bag.add_argument("--out", default="rangefuse-bag",
                     help="folder for observations.csv and the rosbag2 'tracks' (default: %(default)s)")  # fmt: skip
    bag.add_argument("--slop", type=_at_least_zero, default=0.1,
                     help="seconds a depth image or scan may be from a frame (default: %(default)s)")  # fmt: skip
    bag.add_argument("--quiet", action="store_true", help="no progress bar")
    bag.set_defaults(run=_bag)
    many = commands.add_parser("batch", help="many videos (or synthetic sequences) in parallel, a tracker each")
    many.add_argument("videos", nargs="*", help="video files, each processed as `rangefuse video` does")
    many.add_argument("--synthetic", type=int, default=0, metavar="N", help="also N synthetic sequences")
    many.add_argument("--frames", type=_positive(int), default=None, help="frames per sequence (synthetic: 100)")
    many.add_argument("--hfov-deg", type=_positive(float, 180.0), default=60.0,
                      help="the videos' horizontal field of view in degrees (default: %(default)s)")  # fmt: skip
    many.add_argument("--detector", default="hog", help="'hog' (default) or module:factory, for the videos")
    many.add_argument("--workers", type=int, default=None,
                      help="worker processes (default: one per core; 0: in this process)")  # fmt: skip
    many.add_argument("--scheduler", default=None, metavar="ADDRESS",
                      help="a running dask scheduler, e.g. tcp://host:8786, instead of a local cluster")  # fmt: skip
    many.add_argument("--serial", action="store_true",
                      help="also run serially: print the speed-up and check the rows are the same")  # fmt: skip
    many.add_argument("--out", default="rangefuse-batch", help="a folder per video in here (default: %(default)s)")
    many.set_defaults(run=_batch)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv in (["--includes"], ["--cmakedir"]):
        from ._paths import get_cmake_dir, get_include

        print(f"-I{get_include()}" if argv[0] == "--includes" else get_cmake_dir())
        return 0
    args = build_parser().parse_args(argv)
    return args.run(args)
