# Parameters of the rangefuse ROS 2 node (docs/ros2.md):
#   rangefuse-ros2 --detector my_detector:make --ros-args --params-file examples/ros2/rangefuse.params.yaml
# Every parameter, with its default unless a comment says otherwise.
rangefuse:
  ros__parameters:
    # topics (remappable as any ROS name)
    camera_info: camera_info
    image: image
    detections: detections
    depth: depth
    scan: scan
    odom: odom
    # ranging: size_prior, depth_map, fusion or lidar (here: the depth map, which needs depth)
    ranger: depth_map
    real_height: 1.7
    # seconds a depth image or scan may be from its frame
    slop: 0.1
    camera.rectified: false
    base_frame: base_link
    # the tracker (rf.Tracker's parameters)
    tracker.accel_sigma: 1.0
    tracker.manoeuvre_sigma: 10.0
    tracker.gate: 0.997
    tracker.n_init: 3
    tracker.max_missed: 5
    tracker.score_threshold: 0.0
    tracker.iou_weight: 0.0
