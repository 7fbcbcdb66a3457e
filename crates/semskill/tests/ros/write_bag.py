"""Writes a rosbag2 MCAP bag of a semskill-demo recording with the independent rosbags package: the gripper on /tf in the world, the cubes on /tf through a camera frame hung on /tf_static, the gripper state on /gripper, the buttons on /buttons. argv: RECORDING BAG_DIR MODE (ok, no-gripper, int-buttons, bad-button, backwards: frame 100's gripper transform stamped 1 s early)."""
import json, sys
from rosbags.rosbag2 import Writer, StoragePlugin
from rosbags.typesys import Stores, get_typestore
ts = get_typestore(Stores.ROS2_HUMBLE)
T = ts.types
TFMessage, TransformStamped = T['tf2_msgs/msg/TFMessage'], T['geometry_msgs/msg/TransformStamped']
Header, Time = T['std_msgs/msg/Header'], T['builtin_interfaces/msg/Time']
Transform, Vector3, Quaternion = T['geometry_msgs/msg/Transform'], T['geometry_msgs/msg/Vector3'], T['geometry_msgs/msg/Quaternion']
Bool, String = T['std_msgs/msg/Bool'], T['std_msgs/msg/String']
recording, out, mode = sys.argv[1], sys.argv[2], sys.argv[3]
BASE = 1_700_000_000 * 10**9

def qmul(a, b):
    ax, ay, az, aw = a; bx, by, bz, bw = b
    return [aw*bx + ax*bw + ay*bz - az*by, aw*by - ax*bz + ay*bw + az*bx,
            aw*bz + ax*by - ay*bx + az*bw, aw*bw - ax*bx - ay*by - az*bz]
def rotate(q, v):
    x, y, z, _ = qmul(qmul(q, [v[0], v[1], v[2], 0.0]), [-q[0], -q[1], -q[2], q[3]])
    return [x, y, z]
def inverse(p, q):
    qi = [-q[0], -q[1], -q[2], q[3]]
    return [-c for c in rotate(qi, p)], qi
def compose(pa, qa, pb, qb):
    return [a + b for a, b in zip(pa, rotate(qa, pb))], qmul(qa, qb)

def tfs(ns, parent, child, p, q):
    return TransformStamped(
        header=Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=parent),
        child_frame_id=child,
        transform=Transform(translation=Vector3(x=p[0], y=p[1], z=p[2]),
                            rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))
def cdr(msg):
    return ts.serialize_cdr(msg, msg.__msgtype__)

# The camera that sees the cubes, and where it hangs in the world.
CAM_P, CAM_Q = [0.45, 0.0, 1.2], [1.0, 0.0, 0.0, 0.0]
lines = open(recording).read().splitlines()
with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as w:
    tf = w.add_connection('/tf', TFMessage.__msgtype__, typestore=ts)
    tf_static = w.add_connection('/tf_static', TFMessage.__msgtype__, typestore=ts)
    grip_type = Bool.__msgtype__
    grip = w.add_connection('/gripper', grip_type, typestore=ts) if mode != 'no-gripper' else None
    btn_type = 'std_msgs/msg/Int32' if mode == 'int-buttons' else String.__msgtype__
    btn = w.add_connection('/buttons', btn_type, typestore=ts)
    # Static: the camera in the world, and a robot link semskill ignores.
    w.write(tf_static, BASE, cdr(TFMessage(transforms=[
        tfs(BASE, 'world', 'camera', CAM_P, CAM_Q),
        tfs(BASE, 'world', 'base_link', [0, 0, 0], [0, 0, 0, 1])])))
    closed = None
    for index, line in enumerate(lines[1:]):
        f = json.loads(line)
        ns = BASE + round(f['t'] * 1e9)
        if grip is not None and f['gripper']['closed'] != closed:
            closed = f['gripper']['closed']
            w.write(grip, ns, cdr(Bool(data=closed)))
        if 'event' in f:
            if mode == 'int-buttons':
                w.write(btn, ns, cdr(T['std_msgs/msg/Int32'](data=1)))
            else:
                text = 'pause' if mode == 'bad-button' else f['event']
                w.write(btn, ns, cdr(String(data=text)))
        g = f['gripper']['pose']
        stamp = ns - 10**9 if mode == 'backwards' and index == 100 else ns
        transforms = [tfs(stamp, 'world', 'gripper', g['p'], g['q'])]
        for o in f['objects']:
            # Seen by the camera: camera_from_object = inverse(world_from_camera) world_from_object.
            ip, iq = inverse(CAM_P, CAM_Q)
            p, q = compose(ip, iq, o['pose']['p'], o['pose']['q'])
            transforms.append(tfs(ns, 'camera', o['id'], p, q))
        w.write(tf, ns, cdr(TFMessage(transforms=transforms)))
print(len(lines) - 1)
