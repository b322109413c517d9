#!/usr/bin/python3
"""Writes the seed corpus of rosbag_reader_fuzz (tests/fuzz/corpus/rosbag_reader_fuzz/): tiny
ROS 1 bags, one message of each type the reader decodes, written by python3-rosbag uncompressed,
lz4 and bz2. The first byte of each seed is the fuzzer's option byte (bit 0: skip damage)."""
import os
import struct
import sys
import tempfile

import rosbag
import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from std_msgs.msg import Int32MultiArray, Int64MultiArray
from tf2_msgs.msg import TFMessage


class Recorder:
    """A rosbag.Bag that keeps only the topics in `keep` (None: every topic)."""

    def __init__(self, bag, keep):
        self.bag, self.keep = bag, keep

    def write(self, topic, msg, t):
        if self.keep is None or topic in self.keep:
            self.bag.write(topic, msg, t)

    def close(self):
        self.bag.close()


TOPICS = ['/cam0/image_raw', '/cam1/image_raw', '/cam0/camera_info', '/cam1/camera_info',
          '/cam0/image_raw/compressed', '/joint_states', '/odom', '/vicon/pose', '/tf_static',
          '/ticks', '/ticks32']


def write(path, compression, keep=None):
    bag = Recorder(rosbag.Bag(path, 'w', compression=compression), keep)
    t = rospy.Time(1, 500)
    img = Image(height=2, width=3, encoding='mono8', step=3, data=bytes(range(6)))
    img.header.stamp = t
    bag.write('/cam0/image_raw', img, t)
    bag.write('/cam1/image_raw', Image(height=1, width=1, encoding='bgr8', step=3,
                                       data=b'\x01\x02\x03'), t)
    info = CameraInfo(width=3, height=2, distortion_model='plumb_bob', D=[0.1, 0, 0, 0, 0])
    info.K = [2, 0, 1, 0, 2, 1, 0, 0, 1]
    info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    info.P = [2, 0, 1, 0, 0, 2, 1, 0, 0, 0, 1, 0]
    bag.write('/cam0/camera_info', info, t)
    info.P = [2, 0, 1, -0.2, 0, 2, 1, 0, 0, 0, 1, 0]
    bag.write('/cam1/camera_info', info, t)
    bag.write('/cam0/image_raw/compressed', CompressedImage(format='png', data=b'\x89PNG'), t)
    bag.write('/joint_states', JointState(name=['left_wheel', 'right_wheel'],
                                          position=[1.0, 2.0]), t)
    odom = Odometry(child_frame_id='base_link')
    odom.pose.pose.orientation.w = 1.0
    bag.write('/odom', odom, t)
    pose = PoseStamped()
    pose.pose.orientation.w = 1.0
    bag.write('/vicon/pose', pose, t)
    tf = TransformStamped(child_frame_id='cam0')
    tf.header.frame_id = 'base_link'
    tf.transform.rotation.w = 1.0
    bag.write('/tf_static', TFMessage(transforms=[tf]), t)
    bag.write('/ticks', Int64MultiArray(data=[10, 11]), t)
    bag.write('/ticks32', Int32MultiArray(data=[10, 11]), t)
    bag.close()


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), 'corpus', 'rosbag_reader_fuzz')
    os.makedirs(out, exist_ok=True)
    seeds = [(c, None, c) for c in ('none', 'lz4', 'bz2')]
    # One small bag per message type too: the definitions of every type make the full one large.
    seeds += [('none', [t], 'only' + t.replace('/', '-')) for t in TOPICS]
    for compression, keep, name in seeds:
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, 'seed.bag')
            write(path, compression, keep)
            data = open(path, 'rb').read()
        # rosbag pads the bag header record to 4 KiB with spaces: the padding is cut to keep
        # seeds small (the reader scans records and does not use index_pos as an offset).
        header_len = struct.unpack_from('<I', data, 13)[0]
        at = 13 + 4 + header_len
        pad = struct.unpack_from('<I', data, at)[0]
        data = data[:at] + struct.pack('<I', 0) + data[at + 4 + pad:]
        for flag in (0, 1) if keep is None else (0,):
            with open(os.path.join(out, '%s-%d.bag' % (name, flag)), 'wb') as f:
                f.write(bytes([flag]) + data)


if __name__ == '__main__':
    main()
