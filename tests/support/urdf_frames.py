"""The transforms a URDF gives its joints at q, computed here from the XML alone, to check
the /tf messages of a recording or of the bridge against something the C++ model library did not
compute: for each joint, parent link -> child link = origin (xyz, rpy: R = Rz(yaw) Ry(pitch)
Rx(roll)) then the motion about or along its axis by its position (0 for a fixed joint).
Plain Python (3x3 lists), so that any python3 runs it."""
import math
import xml.etree.ElementTree as ET


class np:  # the few numpy operations used here, on lists
    @staticmethod
    def array(a):
        return [list(r) for r in a] if a and isinstance(a[0], (list, tuple)) else list(a)

    @staticmethod
    def eye(n):
        return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]

    @staticmethod
    def zeros(n):
        return [0.0] * n


def _mm(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _mv(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def _add(a, b):
    return [x + y for x, y in zip(a, b)]


def norm(x):
    """Euclidean norm of a vector, Frobenius norm of a matrix."""
    flat = [v for r in x for v in r] if x and isinstance(x[0], list) else x
    return math.sqrt(sum(v * v for v in flat))


def diff(a, b):
    if a and isinstance(a[0], list):
        return [[x - y for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]
    return [x - y for x, y in zip(a, b)]


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return _mm(rz, _mm(ry, rx))


def _axis_angle(axis, angle):
    n = norm(axis)
    a = [v / n for v in axis]
    k = [[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]]
    kk = _mm(k, k)
    s, c = math.sin(angle), 1 - math.cos(angle)
    return [[(1.0 if i == j else 0.0) + s * k[i][j] + c * kk[i][j] for j in range(3)] for i in range(3)]


def quat_matrix(x, y, z, w):
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


class UrdfFrames:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}  # child link -> joint
        for j in root.findall("joint"):
            o = j.find("origin")
            xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
            rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
            ax = j.find("axis")
            axis = [float(v) for v in (ax.get("xyz") if ax is not None else "1 0 0").split()]
            self.joints[j.find("child").get("link")] = {
                "name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"),
                "p": xyz, "R": _rpy(*rpy), "axis": axis}

    def transform(self, child, positions):
        """(parent, R, p) of the joint whose child is `child`; positions: {joint name: value}."""
        j = self.joints[child]
        q = positions.get(j["name"], 0.0)
        R, p = j["R"], list(j["p"])
        if j["type"] in ("revolute", "continuous"):
            R = _mm(R, _axis_angle(j["axis"], q))
        elif j["type"] == "prismatic":
            n = norm(j["axis"])
            p = _add(p, _mv(R, [v / n * q for v in j["axis"]]))
        return j["parent"], R, p


def tf_errors(frames, tf_message, positions):
    """Largest translation (m) and rotation (Frobenius of R_tf - R_urdf) differences over a
    tf2_msgs/TFMessage (decoded: {transforms: [{header, child_frame_id, transform}]}), and the
    transforms whose parent is not the URDF's."""
    worst_p, worst_r, wrong_parent = 0.0, 0.0, []
    for t in tf_message["transforms"]:
        parent, R, p = frames.transform(t["child_frame_id"], positions)
        if parent != t["header"]["frame_id"]:
            wrong_parent.append((t["header"]["frame_id"], t["child_frame_id"], parent))
        tr, rot = t["transform"]["translation"], t["transform"]["rotation"]
        worst_p = max(worst_p, norm(diff([tr["x"], tr["y"], tr["z"]], p)))
        worst_r = max(worst_r, norm(diff(quat_matrix(rot["x"], rot["y"], rot["z"], rot["w"]), R)))
    return worst_p, worst_r, wrong_parent


def compose(tf_message, root, tip):
    """The pose (R, p) of `tip` in `root` composed from the message's transforms."""
    by_child = {t["child_frame_id"]: t for t in tf_message["transforms"]}
    R, p = np.eye(3), np.zeros(3)
    frame = tip
    chain = []
    while frame != root:
        if frame not in by_child:
            raise KeyError("no transform to %s" % frame)
        chain.append(by_child[frame])
        frame = by_child[frame]["header"]["frame_id"]
    for t in reversed(chain):
        tr, rot = t["transform"]["translation"], t["transform"]["rotation"]
        Rt = quat_matrix(rot["x"], rot["y"], rot["z"], rot["w"])
        p = _add(p, _mv(R, [tr["x"], tr["y"], tr["z"]]))
        R = _mm(R, Rt)
    return R, p
