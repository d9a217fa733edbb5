# Shared by the experiment scripts of this folder (python3 with numpy; not a
# project dependency, and not run by the tests): the GT ellipses of a dataset,
# paper eq. 1 offsets on Q, the Gaussian of an ellipse and the KL divergence
# of eq. 4, the canonical ellipse, and offsets back to an ellipse.
import glob, json, math, os
import numpy as np


def load_gt(data):
    """(scene_id, im_id, inst_id) -> GT ellipse entry, for entries with an ellipse and Q."""
    gt = {}
    for f in glob.glob(os.path.join(data, '*', '*', 'scene_gt_ellipse.json')):
        sid = int(os.path.basename(os.path.dirname(f)))
        for im, lst in json.load(open(f)).items():
            for g in lst:
                if g.get('ellipse') and g.get('Q'):
                    gt[(sid, int(im), g['inst_id'])] = g
    return gt


def offsets(e, q):
    cx, cy, a, b, th = e; qx, qy, ql = q
    el = 2 * math.sqrt(a * a + b * b); s = ql / el
    return np.array([(cx - qx) / el, (cy - qy) / el, math.log(2 * a / el),
                     math.log(2 * b / el), th / math.pi, math.log((s + 1) / 2)])


def cov(e):
    cx, cy, a, b, th = e
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    return np.array([cx, cy]), R @ np.diag([a * a, b * b]) @ R.T


def kl(g, p):
    mg, Sg = cov(g); mp, Sp = cov(p); Si = np.linalg.inv(Sp); d = mp - mg
    return 0.5 * np.trace(Si @ Sg) + 0.5 * d @ Si @ d - 1 + 0.5 * math.log(np.linalg.det(Sp) / np.linalg.det(Sg))


def canon(e):
    cx, cy, a, b, th = e
    if b > a: a, b, th = b, a, th + math.pi / 2
    th = (th + math.pi / 2) % math.pi - math.pi / 2
    if th <= -math.pi / 2 + 1e-15: th += math.pi
    return [cx, cy, a, b, th]


def decode(d, q):
    qx, qy, ql = q; s = 2 * math.exp(d[5]) - 1
    el = ql / s
    return [qx + d[0] * el, qy + d[1] * el, math.exp(d[2]) * el / 2, math.exp(d[3]) * el / 2, math.pi * d[4]]


def draw_whole(e, grow, rng):
    """One draw of noise on the ellipse as a whole: centre shift, common scale,
    aspect and angle, each growing with `grow`."""
    cx, cy, a, b, th = e; el = 2 * math.sqrt(a * a + b * b)
    z = rng.standard_normal(5)
    sc = math.exp(0.04 * grow * z[2]); asp = math.exp(0.03 * grow * z[3] / 2)
    return canon([cx + 0.01 * grow * el * z[0], cy + 0.01 * grow * el * z[1],
                  a * sc * asp, b * sc / asp, th + 0.01 * math.pi * grow * z[4]])
