"""forage's golden CDR bytes (tests/golden/*.hex, which forage's encoder must
reproduce: tests/golden.rs) against an independent encoder, the PyPI package
rosbags (ROS 2 Jazzy type store)."""

from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

GOLDEN = Path(__file__).resolve().parent.parent / "golden"
TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types


def golden(name):
    return bytes.fromhex((GOLDEN / name).read_text())


def vec3(x, y, z):
    return T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def test_twist_matches_rosbags():
    msg = T["geometry_msgs/msg/Twist"](linear=vec3(0.5, -0.25, 0.0), angular=vec3(0.0, 0.0, 1.0))
    assert bytes(TS.serialize_cdr(msg, "geometry_msgs/msg/Twist")) == golden("twist.hex")


def test_odometry_matches_rosbags():
    pose_cov = np.zeros(36)
    pose_cov[0], pose_cov[35] = 0.25, 2.0
    twist_cov = np.zeros(36)
    twist_cov[7] = 1.0
    msg = T["nav_msgs/msg/Odometry"](
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=500_000_000), frame_id="odom"
        ),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=2.0, y=-1.0, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            ),
            covariance=pose_cov,
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec3(0.5, 0.0, 0.0), angular=vec3(0.0, 0.0, -0.25)),
            covariance=twist_cov,
        ),
    )
    assert bytes(TS.serialize_cdr(msg, "nav_msgs/msg/Odometry")) == golden("odometry.hex")


def test_type_hashes_match_rosbags():
    # The hashes forage puts in its key expressions (crates/forage-robots/src/msg.rs).
    src = (GOLDEN.parent.parent / "src" / "msg.rs").read_text()
    for ty in ("geometry_msgs/msg/Twist", "nav_msgs/msg/Odometry"):
        assert TS.hash_rihs01(ty) in src, ty
