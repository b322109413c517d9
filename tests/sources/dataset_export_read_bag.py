#!/usr/bin/python3
"""Reads a bag written by `stereobench dataset export --format rosbag` with ROS's own reader
(Debian's python3-rosbag: rosbag.Bag, read_messages with the classes rebuilt from the connection
headers, and the bag's index through get_type_and_topic_info), and prints what the test checks,
one `key value` line each:

  topic TOPIC TYPE COUNT            from the index (get_type_and_topic_info)
  read TOPIC COUNT                  messages read_messages() gave
  image.left encoding W H step bytes first_pixel stamp_ns frame_id
  info.right P0 P2 P3 P5 P6 D_len distortion_model
  ticks.first T_NS LEFT RIGHT
  gt.first STAMP_NS X Y Z QX QY QZ QW
  tf PARENT CHILD TX TY TZ QX QY QZ QW
  odom.first STAMP_NS FRAME CHILD X Y Z QX QY QZ QW VX VY VZ WX WY WZ  (/odom, nav_msgs/Odometry)
  odom.covariance POSE[0] POSE[7] POSE[35] TWIST[0] TWIST[7] TWIST[35] TWIST[1] NONZERO_POSE
  odom.md5 SAME|DIFFERENT   the bag's class against Debian's nav_msgs.msg.Odometry

  dataset_export_read_bag.py BAG
"""
import sys

import rosbag


def ns(stamp):
    return stamp.secs * 1000000000 + stamp.nsecs


def main():
    bag = rosbag.Bag(sys.argv[1])
    info = bag.get_type_and_topic_info()
    for topic, t in sorted(info.topics.items()):
        print('topic', topic, t.msg_type, t.message_count)
    counts = {}
    firsts = {}
    for topic, msg, t in bag.read_messages():
        counts[topic] = counts.get(topic, 0) + 1
        firsts.setdefault(topic, (msg, t))
    for topic in sorted(counts):
        print('read', topic, counts[topic])
    img, _ = firsts['/stereo/left/image_raw']
    data = bytearray(img.data)
    print('image.left', img.encoding, img.width, img.height, img.step, len(data), data[0],
          ns(img.header.stamp), img.header.frame_id)
    ci, _ = firsts['/stereo/right/camera_info']
    print('info.right', repr(ci.P[0]), repr(ci.P[2]), repr(ci.P[3]), repr(ci.P[5]), repr(ci.P[6]),
          len(ci.D), ci.distortion_model)
    if '/wheel_ticks' in firsts:
        m, t = firsts['/wheel_ticks']
        print('ticks.first', ns(t), m.data[0], m.data[1])
    if '/groundtruth' in firsts:
        m, _ = firsts['/groundtruth']
        p, q = m.pose.position, m.pose.orientation
        print('gt.first', ns(m.header.stamp), repr(p.x), repr(p.y), repr(p.z), repr(q.x),
              repr(q.y), repr(q.z), repr(q.w))
    if '/odom' in firsts:
        from nav_msgs.msg import Odometry
        m, _ = firsts['/odom']
        p, q = m.pose.pose.position, m.pose.pose.orientation
        v, w = m.twist.twist.linear, m.twist.twist.angular
        print('odom.first', ns(m.header.stamp), m.header.frame_id, m.child_frame_id,
              *[repr(x) for x in (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z)])
        pc, tc = m.pose.covariance, m.twist.covariance
        print('odom.covariance', *[repr(x) for x in (pc[0], pc[7], pc[35], tc[0], tc[7], tc[35],
                                                      tc[1])], sum(1 for x in pc if x != 0))
        print('odom.md5', 'SAME' if m._md5sum == Odometry._md5sum else 'DIFFERENT')
    m, _ = firsts['/tf_static']
    tf = m.transforms[0]
    tr, r = tf.transform.translation, tf.transform.rotation
    print('tf', tf.header.frame_id, tf.child_frame_id, repr(tr.x), repr(tr.y), repr(tr.z),
          repr(r.x), repr(r.y), repr(r.z), repr(r.w))
    bag.close()


if __name__ == '__main__':
    main()
