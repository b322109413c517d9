#!/usr/bin/python3
"""Turns stereobench sequences into ROS bags for the rosbag source's tests.

ROS 1 bags are written by ROS's own Python library (Debian's python3-rosbag, with the message
classes of python3-sensor-msgs, -geometry-msgs, -nav-msgs, -tf2-msgs, -std-msgs), not by an
inverse of our reader. ROS 2 has no library in Debian: its sqlite3 bags are written here with
Python's sqlite3 and the small CDR encoder below, written from the CDR specification (OMG DDS-XTypes
XCDR1, as ROS 2's Fast-CDR emits it) independently of the C++ reader.

  rosbag_make_bags.py ros1-native NATIVE_DIR OUT.bag [options]
  rosbag_make_bags.py ros2-native NATIVE_DIR OUT_DIR [options]
  rosbag_make_bags.py ros1-kitti KITTI_SEQUENCE_DIR OUT.bag --frames N

Options (native): --encoding mono8|bgr8|rgb8|png|mono16, --compression none|bz2|lz4,
--odometry joints|ticks|navodom|velocities|none (navodom: nav_msgs/Odometry on /odom whose poses
are the wheel ticks integrated with the source's kinematics, twists the mean velocities over each
tick interval; velocities: JointState with wheel velocities only, no positions),
--odom-covariance none|twist (navodom: twist covariance diag 1e-4, else zeros = unknown),
--groundtruth pose|odom|tum|none (odom: nav_msgs/Odometry), --frames N, --swap-left K (swaps the
stamps of left images K and K+1: out of order), --drop-right K,... (right images left out:
unpaired), --no-tf, --distortion K1 (camera_info with radial distortion k1: the reader remaps).
"""
import argparse
import math
import os
import shutil
import sqlite3
import struct
import sys

import yaml


def read_csv(path):
    rows = []
    with open(path) as f:
        header = None
        for line in f:
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            if header is None:
                header = line.split(',')
                continue
            rows.append(line.split(','))
    return rows


def native_sequence(d, frames):
    calib = yaml.safe_load(open(os.path.join(d, 'calib.yaml')))
    seq = {'calib': calib, 'frames': [], 'odometry': [], 'groundtruth': []}
    for row in read_csv(os.path.join(d, 'frames.csv'))[:frames or None]:
        seq['frames'].append((int(row[0]), os.path.join(d, row[1]), os.path.join(d, row[2])))
    last_t = seq['frames'][-1][0]
    if os.path.exists(os.path.join(d, 'odometry.csv')):
        for row in read_csv(os.path.join(d, 'odometry.csv')):
            if int(row[0]) <= last_t:
                seq['odometry'].append((int(row[0]), int(row[1]), int(row[2])))
    if os.path.exists(os.path.join(d, 'groundtruth.csv')):
        for row in read_csv(os.path.join(d, 'groundtruth.csv')):
            if int(row[0]) <= last_t:
                # Kept as text: the native reader parses the same digits into the same doubles.
                seq['groundtruth'].append((int(row[0]), row[1:]))
    seq['robot'] = yaml.safe_load(open(os.path.join(d, 'robot.yaml')))
    return seq


def gray_pixels(png_path):
    from PIL import Image
    img = Image.open(png_path)
    if img.mode != 'L':
        raise SystemExit(png_path + ': expected an 8-bit grey PNG, got mode ' + img.mode)
    return img.size[0], img.size[1], img.tobytes()


def image_payload(png_path, encoding):
    """(width, height, encoding, step, data) of a raw Image, or None for png (CompressedImage)."""
    if encoding == 'png':
        return None
    w, h, g = gray_pixels(png_path)
    if encoding == 'mono8':
        return w, h, 'mono8', w, g
    if encoding in ('bgr8', 'rgb8'):
        # Grey in all three channels: OpenCV's grey conversion gives the same byte back.
        out = bytearray(len(g) * 3)
        out[0::3] = g
        out[1::3] = g
        out[2::3] = g
        return w, h, encoding, 3 * w, bytes(out)
    if encoding == 'mono16':
        out = bytearray(len(g) * 2)
        out[1::2] = g
        return w, h, 'mono16', 2 * w, bytes(out)
    raise SystemExit('unknown encoding ' + encoding)


def baseline_tx(fx, baseline):
    """P[3] of the right camera, -fx * B, nudged to the double for which -P[3] / fx == B."""
    tx = -fx * baseline
    for _ in range(64):
        if -tx / fx == baseline:
            return tx
        tx = math.nextafter(tx, -math.inf if -tx / fx < baseline else math.inf)
    raise SystemExit('no P[3] gives the baseline back exactly')


DISTORTION_K1 = 0.0  # --distortion: k1 written into both camera_info messages


def camera_info_fields(calib, right):
    fx, fy, cx, cy = calib['fx'], calib['fy'], calib['cx'], calib['cy']
    tx = baseline_tx(fx, calib['baseline_m']) if right else 0.0
    return {
        'width': calib['width'], 'height': calib['height'], 'distortion_model': 'plumb_bob',
        'D': [DISTORTION_K1, 0.0, 0.0, 0.0, 0.0], 'K': [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
        'R': [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        'P': [fx, 0.0, cx, tx, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
    }


def robot_from_cam(calib):
    """(translation, quaternion xyzw) of calib.yaml's robot_from_cam (map form)."""
    rc = calib.get('robot_from_cam')
    if not isinstance(rc, dict):
        raise SystemExit('calib.yaml: expected robot_from_cam as translation + quaternion')
    return rc['translation'], rc['quaternion']


def wheel_delta(robot, d_left, d_right):
    """(dx, dy, dtheta) of an encoder increment: the exact arc, as kinematics.cc's WheelDelta."""
    m_per_tick = 2.0 * math.pi * robot['wheel_radius_m'] / robot['ticks_per_rev']
    dl, dr = d_left * m_per_tick, d_right * m_per_tick
    ds = 0.5 * (dl + dr)
    dtheta = (dr - dl) / robot['wheel_base_m']
    if abs(dtheta) < 1e-9:
        return ds, 0.0, dtheta, ds
    radius = ds / dtheta
    return radius * math.sin(dtheta), radius * (1.0 - math.cos(dtheta)), dtheta, ds


def integrated_odometry(seq):
    """Per tick sample (t, x, y, theta, v, w, dl_rad_per_s, dr_rad_per_s): the ticks integrated
    from the first sample (the pose), the mean robot and wheel velocities over the interval that
    closes at the sample (0 at the first)."""
    robot = seq['robot']
    out = []
    x = y = theta = 0.0
    prev = None
    rad_per_tick = 2.0 * math.pi / robot['ticks_per_rev']
    for t, lt, rt in seq['odometry']:
        v = w = wl = wr = 0.0
        if prev is not None:
            dx, dy, dth, ds = wheel_delta(robot, lt - prev[1], rt - prev[2])
            c, s = math.cos(theta), math.sin(theta)
            x, y, theta = x + c * dx - s * dy, y + s * dx + c * dy, theta + dth
            dt = (t - prev[0]) * 1e-9
            v, w = ds / dt, dth / dt
            wl, wr = (lt - prev[1]) * rad_per_tick / dt, (rt - prev[2]) * rad_per_tick / dt
        out.append((t, x, y, theta, v, w, wl, wr))
        prev = (t, lt, rt)
    return out


def plan(seq, args):
    """Per frame: (left stamp, right stamp or None); the test options applied."""
    stamps = [[t, t] for t, _, _ in seq['frames']]
    drop = set(int(k) for k in args.drop_right.split(',')) if args.drop_right else set()
    for k in drop:
        stamps[k][1] = None
    return stamps, drop


# ---------------------------------------------------------------------------------------------
# ROS 1, through rosbag.


def write_ros1_native(seq, out, args):
    import rosbag
    import rospy
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
    from std_msgs.msg import Int64MultiArray
    from tf2_msgs.msg import TFMessage

    def time(t_ns):
        return rospy.Time(t_ns // 1000000000, t_ns % 1000000000)

    def header(msg, t_ns, frame):
        msg.header.stamp = time(t_ns)
        msg.header.frame_id = frame

    calib = seq['calib']
    bag = rosbag.Bag(out, 'w', compression=args.compression)
    try:
        first_t = seq['frames'][0][0]
        if not args.no_tf:
            tr, q = robot_from_cam(calib)
            tf = TransformStamped()
            header(tf, first_t, 'base_link')
            tf.child_frame_id = 'cam0'
            (tf.transform.translation.x, tf.transform.translation.y,
             tf.transform.translation.z) = tr
            (tf.transform.rotation.x, tf.transform.rotation.y, tf.transform.rotation.z,
             tf.transform.rotation.w) = q
            bag.write('/tf_static', TFMessage(transforms=[tf]), time(first_t))
        stamps, drop = plan(seq, args)
        if args.swap_left is not None:
            k = args.swap_left
            stamps[k][0], stamps[k + 1][0] = stamps[k + 1][0], stamps[k][0]
        odometry = list(seq['odometry'])
        integrated = {row[0]: row for row in integrated_odometry(seq)}
        gt = list(seq['groundtruth'])
        suffix = '/compressed' if args.encoding == 'png' else ''
        for i, (t, left_png, right_png) in enumerate(seq['frames']):
            # Odometry and ground truth up to this frame go first, as a recorder would see them.
            while odometry and odometry[0][0] <= t:
                ot, lt, rt = odometry.pop(0)
                if args.odometry == 'navodom':
                    from nav_msgs.msg import Odometry
                    _, x, y, theta, v, w, _, _ = integrated[ot]
                    o = Odometry()
                    header(o, ot, 'odom')
                    o.child_frame_id = 'base_link'
                    o.pose.pose.position.x, o.pose.pose.position.y = x, y
                    o.pose.pose.orientation.z = math.sin(0.5 * theta)
                    o.pose.pose.orientation.w = math.cos(0.5 * theta)
                    o.twist.twist.linear.x, o.twist.twist.angular.z = v, w
                    if args.odom_covariance == 'twist':
                        o.twist.covariance = [1e-4 if k % 7 == 0 else 0.0 for k in range(36)]  # 1 cm/s
                    bag.write('/odom', o, time(ot))
                elif args.odometry == 'velocities':
                    _, _, _, _, _, _, wl, wr = integrated[ot]
                    js = JointState()
                    header(js, ot, '')
                    js.name = ['left_wheel_joint', 'right_wheel_joint']
                    js.velocity = [wl, wr]
                    bag.write('/joint_states', js, time(ot))
                elif args.odometry == 'joints':
                    js = JointState()
                    header(js, ot, '')
                    js.name = ['left_wheel_joint', 'right_wheel_joint']
                    scale = 2 * math.pi / seq['robot']['ticks_per_rev']
                    js.position = [lt * scale, rt * scale]
                    bag.write('/joint_states', js, time(ot))
                elif args.odometry == 'ticks':
                    bag.write('/wheel_ticks', Int64MultiArray(data=[lt, rt]), time(ot))
            while gt and gt[0][0] <= t and args.groundtruth in ('pose', 'odom'):
                gt_t, v = gt.pop(0)
                if args.groundtruth == 'odom':
                    from nav_msgs.msg import Odometry
                    o = Odometry()
                    header(o, gt_t, 'odom')
                    o.child_frame_id = 'base_link'
                    o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = \
                        map(float, v[0:3])
                    (o.pose.pose.orientation.x, o.pose.pose.orientation.y,
                     o.pose.pose.orientation.z, o.pose.pose.orientation.w) = map(float, v[3:7])
                    o.pose.covariance = [0.01 * k for k in range(36)]
                    o.twist.twist.linear.x, o.twist.twist.angular.z = 0.4, gt_t * 1e-9
                    bag.write('/odom', o, time(gt_t))
                    continue
                p = PoseStamped()
                header(p, gt_t, 'world')
                p.pose.position.x, p.pose.position.y, p.pose.position.z = map(float, v[0:3])
                (p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z,
                 p.pose.orientation.w) = map(float, v[3:7])
                bag.write('/groundtruth/pose', p, time(gt_t))
            for side, png, frame in (('left', left_png, 'cam0'), ('right', right_png, 'cam1')):
                stamp = stamps[i][0 if side == 'left' else 1]
                if stamp is None:
                    continue
                name = '/stereo/%s/' % side
                info = CameraInfo()
                header(info, stamp, frame)
                for k, v in camera_info_fields(calib, side == 'right').items():
                    setattr(info, k, v)
                bag.write(name + 'camera_info', info, time(t))
                payload = image_payload(png, args.encoding)
                if payload is None:
                    msg = CompressedImage()
                    header(msg, stamp, frame)
                    msg.format = 'mono8; png compressed'
                    msg.data = open(png, 'rb').read()
                else:
                    msg = Image()
                    header(msg, stamp, frame)
                    msg.width, msg.height, msg.encoding, msg.step, msg.data = payload
                    msg.is_bigendian = 0
                bag.write(name + 'image_raw' + suffix, msg, time(t))
    finally:
        bag.close()


def write_ros1_kitti(seq_dir, out, frames):
    import rosbag
    import rospy
    from sensor_msgs.msg import CameraInfo, CompressedImage

    calib = {}
    for line in open(os.path.join(seq_dir, 'calib.txt')):
        parts = line.split()
        if parts:
            calib[parts[0].rstrip(':')] = [float(x) for x in parts[1:]]
    times = [float(line) for line in open(os.path.join(seq_dir, 'times.txt')) if line.strip()]
    bag = rosbag.Bag(out, 'w')
    try:
        for i, t_s in enumerate(times[:frames]):
            # As the kitti source rounds times.txt: llround(t_s * 1e9).
            t_ns = int(math.floor(t_s * 1e9 + 0.5))
            stamp = rospy.Time(t_ns // 1000000000, t_ns % 1000000000)
            for cam, side in ((0, 'left'), (1, 'right')):
                p = calib['P%d' % cam]
                info = CameraInfo()
                info.header.stamp = stamp
                info.header.frame_id = 'camera_gray_' + side
                png = os.path.join(seq_dir, 'image_%d' % cam, '%06d.png' % i)
                from PIL import Image as PilImage
                info.width, info.height = PilImage.open(png).size
                info.distortion_model = 'plumb_bob'
                info.D = [0.0] * 5
                info.K = [p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10]]
                info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
                info.P = p
                bag.write('/kitti/camera_gray_%s/camera_info' % side, info, stamp)
                msg = CompressedImage()
                msg.header = info.header
                msg.format = 'mono8; png compressed'
                msg.data = open(png, 'rb').read()
                bag.write('/kitti/camera_gray_%s/image_raw/compressed' % side, msg, stamp)
    finally:
        bag.close()


# ---------------------------------------------------------------------------------------------
# ROS 2: sqlite3 + an independent CDR encoder.


class Cdr:
    """Little-endian XCDR1: 4-byte encapsulation header, primitives aligned to their size from
    the end of that header, strings as uint32 length (NUL included) + bytes + NUL."""

    def __init__(self):
        self.b = bytearray(b'\x00\x01\x00\x00')

    def align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def prim(self, fmt, v):
        size = struct.calcsize('<' + fmt)
        self.align(size)
        self.b += struct.pack('<' + fmt, v)

    def u8(self, v): self.prim('B', v)
    def u32(self, v): self.prim('I', v)
    def i32(self, v): self.prim('i', v)
    def i64(self, v): self.prim('q', v)
    def f64(self, v): self.prim('d', v)

    def string(self, s):
        data = s.encode() + b'\x00'
        self.u32(len(data))
        self.b += data

    def header(self, t_ns, frame):
        self.i32(t_ns // 1000000000)
        self.u32(t_ns % 1000000000)
        self.string(frame)

    def f64s(self, values, sized=True):
        if sized:
            self.u32(len(values))
        for v in values:
            self.f64(v)

    def octets(self, data):
        self.u32(len(data))
        self.b += data


def cdr_camera_info(t_ns, frame, f):
    c = Cdr()
    c.header(t_ns, frame)
    c.u32(f['height'])
    c.u32(f['width'])
    c.string(f['distortion_model'])
    c.f64s(f['D'])
    c.f64s(f['K'], False)
    c.f64s(f['R'], False)
    c.f64s(f['P'], False)
    c.u32(0)
    c.u32(0)  # binning
    for _ in range(4):
        c.u32(0)  # roi
    c.u8(0)  # do_rectify
    return bytes(c.b)


def cdr_image(t_ns, frame, payload):
    w, h, enc, step, data = payload
    c = Cdr()
    c.header(t_ns, frame)
    c.u32(h)
    c.u32(w)
    c.string(enc)
    c.u8(0)
    c.u32(step)
    c.octets(data)
    return bytes(c.b)


def cdr_compressed(t_ns, frame, data):
    c = Cdr()
    c.header(t_ns, frame)
    c.string('mono8; png compressed')
    c.octets(data)
    return bytes(c.b)


def cdr_joint_state(t_ns, positions):
    c = Cdr()
    c.header(t_ns, '')
    c.u32(2)
    c.string('left_wheel_joint')
    c.string('right_wheel_joint')
    c.f64s(positions)
    c.f64s([])
    c.f64s([])
    return bytes(c.b)


def cdr_pose_stamped(t_ns, v):
    c = Cdr()
    c.header(t_ns, 'world')
    for x in v:
        c.f64(float(x))
    return bytes(c.b)


def cdr_odometry(t_ns, v):
    c = Cdr()
    c.header(t_ns, 'odom')
    c.string('base_link')
    for x in v:
        c.f64(float(x))
    c.f64s([0.01 * k for k in range(36)], False)
    c.f64s([0.4, 0.0, 0.0, 0.0, 0.0, t_ns * 1e-9], False)
    c.f64s([0.0] * 36, False)
    return bytes(c.b)


def cdr_tf(t_ns, translation, q):
    c = Cdr()
    c.u32(1)
    c.header(t_ns, 'base_link')
    c.string('cam0')
    for x in list(translation) + list(q):
        c.f64(float(x))
    return bytes(c.b)


def write_ros2_native(seq, out_dir, args):
    if os.path.exists(out_dir):
        shutil.rmtree(out_dir)
    os.makedirs(out_dir)
    db_name = os.path.basename(os.path.normpath(out_dir)) + '_0.db3'
    db = sqlite3.connect(os.path.join(out_dir, db_name))
    # The schema of rosbag2_storage_default_plugins (sqlite3 storage).
    db.execute('CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,'
               ' serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)')
    db.execute('CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,'
               ' timestamp INTEGER NOT NULL, data BLOB NOT NULL)')
    topics = {}
    counts = {}

    def topic(name, type_):
        if name not in topics:
            topics[name] = (len(topics) + 1, type_)
            db.execute('INSERT INTO topics VALUES (?, ?, ?, ?, ?)',
                       (topics[name][0], name, type_, 'cdr', ''))
        return topics[name][0]

    def write(name, type_, t_ns, data):
        db.execute('INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)',
                   (topic(name, type_), t_ns, data))
        counts[name] = counts.get(name, 0) + 1

    calib = seq['calib']
    first_t = seq['frames'][0][0]
    if not args.no_tf:
        tr, q = robot_from_cam(calib)
        write('/tf_static', 'tf2_msgs/msg/TFMessage', first_t, cdr_tf(first_t, tr, q))
    odometry = list(seq['odometry'])
    gt = list(seq['groundtruth'])
    stamps, drop = plan(seq, args)
    suffix = '/compressed' if args.encoding == 'png' else ''
    for i, (t, left_png, right_png) in enumerate(seq['frames']):
        while odometry and odometry[0][0] <= t:
            ot, lt, rt = odometry.pop(0)
            scale = 2 * math.pi / seq['robot']['ticks_per_rev']
            if args.odometry == 'joints':
                write('/joint_states', 'sensor_msgs/msg/JointState', ot,
                      cdr_joint_state(ot, [lt * scale, rt * scale]))
        while gt and gt[0][0] <= t and args.groundtruth in ('pose', 'odom'):
            gt_t, v = gt.pop(0)
            if args.groundtruth == 'odom':
                write('/odom', 'nav_msgs/msg/Odometry', gt_t, cdr_odometry(gt_t, v))
                continue
            write('/groundtruth/pose', 'geometry_msgs/msg/PoseStamped', gt_t,
                  cdr_pose_stamped(gt_t, v))
        for side, png, frame in (('left', left_png, 'cam0'), ('right', right_png, 'cam1')):
            stamp = stamps[i][0 if side == 'left' else 1]
            if stamp is None:
                continue
            name = '/stereo/%s/' % side
            write(name + 'camera_info', 'sensor_msgs/msg/CameraInfo', t,
                  cdr_camera_info(stamp, frame, camera_info_fields(calib, side == 'right')))
            payload = image_payload(png, args.encoding)
            if payload is None:
                write(name + 'image_raw' + suffix, 'sensor_msgs/msg/CompressedImage', t,
                      cdr_compressed(stamp, frame, open(png, 'rb').read()))
            else:
                write(name + 'image_raw', 'sensor_msgs/msg/Image', t, cdr_image(stamp, frame, payload))
    db.commit()
    db.close()
    meta = {'rosbag2_bagfile_information': {
        'version': 5, 'storage_identifier': 'sqlite3', 'relative_file_paths': [db_name],
        'duration': {'nanoseconds': seq['frames'][-1][0] - first_t},
        'starting_time': {'nanoseconds_since_epoch': first_t},
        'message_count': sum(counts.values()),
        'topics_with_message_count': [
            {'topic_metadata': {'name': n, 'type': topics[n][1], 'serialization_format': 'cdr',
                                'offered_qos_profiles': ''}, 'message_count': counts[n]}
            for n in topics],
        'compression_format': '', 'compression_mode': ''}}
    with open(os.path.join(out_dir, 'metadata.yaml'), 'w') as f:
        yaml.safe_dump(meta, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument('kind', choices=['ros1-native', 'ros2-native', 'ros1-kitti'])
    ap.add_argument('input')
    ap.add_argument('output')
    ap.add_argument('--encoding', default='mono8')
    ap.add_argument('--compression', default='none', choices=['none', 'bz2', 'lz4'])
    ap.add_argument('--odometry', default='joints',
                    choices=['joints', 'ticks', 'navodom', 'velocities', 'none'])
    ap.add_argument('--odom-covariance', default='none', choices=['none', 'twist'])
    ap.add_argument('--groundtruth', default='pose', choices=['pose', 'odom', 'tum', 'none'])
    ap.add_argument('--frames', type=int, default=0)
    ap.add_argument('--swap-left', type=int, default=None)
    ap.add_argument('--drop-right', default='')
    ap.add_argument('--no-tf', action='store_true')
    ap.add_argument('--distortion', type=float, default=0.0)
    args = ap.parse_args()
    global DISTORTION_K1
    DISTORTION_K1 = args.distortion
    if args.kind == 'ros1-kitti':
        write_ros1_kitti(args.input, args.output, args.frames or None)
        return
    seq = native_sequence(args.input, args.frames)
    out_dir = args.output if args.kind == 'ros2-native' else os.path.dirname(
        os.path.abspath(args.output))
    if args.kind == 'ros1-native':
        write_ros1_native(seq, args.output, args)
    else:
        write_ros2_native(seq, args.output, args)
    # The wheel model goes beside the bag (the rosbag source reads robot.yaml there).
    if args.odometry not in ('none', 'navodom'):
        shutil.copy(os.path.join(args.input, 'robot.yaml'), os.path.join(out_dir, 'robot.yaml'))
    if args.groundtruth == 'tum':
        with open(os.path.join(out_dir, 'groundtruth.tum'), 'w') as f:
            for t, v in seq['groundtruth']:
                f.write('%d.%09d %s\n' % (t // 1000000000, t % 1000000000, ' '.join(v)))


if __name__ == '__main__':
    sys.exit(main())
