# Shared by the experiment scripts of this folder (python3 with numpy; not a
# project dependency, and not run by the tests): the GT ellipses of a dataset,
# paper eq. 1 offsets on Q, the Gaussian of an ellipse and the KL divergence
# of eq. 4, the canonical ellipse, offsets back to an ellipse, whole-ellipse
# noise and the frame of the scripts that rewrite detections with it.
import glob, json, math, os, sys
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


def noisy_detections(sample):
    """`SCRIPT DATA SRC OUT`: SRC's detections rewritten and written to OUT.
    Each detection's GT entry gives its ellipse e and Q, grow = 1 + 3 (1 -
    visib_fract), and an rng seeded from its (scene_id, im_id, inst_id);
    sample(e, grow, rng) returns the detection's ellipse and a list of pairs
    (f, divergence): the ellipses f give the offsets' marginal stds (sigma),
    the divergences sigma_obs, their RMS."""
    data, src, out = sys.argv[1], sys.argv[2], sys.argv[3]
    gt = load_gt(data)
    dets = json.load(open(src))
    outl = []
    for d in dets['detections']:
        k = (d['scene_id'], d['im_id'], d.get('inst_id'))
        g = gt[k]; q = g['Q']; e = g['ellipse']; grow = 1 + 3 * (1 - min(max(g['visib_fract'], 0), 1))
        rng = np.random.default_rng(hash(k) % (2**32))
        go = offsets(e, q)
        p, draws = sample(e, grow, rng)
        offs, kls = [], []
        for f, divergence in draws:
            o = offsets(f, q) - go; o[4] = (o[4] + 0.5) % 1 - 0.5
            offs.append(o); kls.append(divergence)
        d['ellipse'] = p; d['offsets'] = list(offsets(p, q)); d['Q'] = q
        d['sigma'] = list(np.sqrt((np.array(offs) ** 2).mean(0)))
        d['sigma_obs'] = math.sqrt(np.mean(np.array(kls) ** 2))
        outl.append(d)
    dets['detections'] = outl
    json.dump(dets, open(out, 'w'))
