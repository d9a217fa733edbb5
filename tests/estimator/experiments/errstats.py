# Error structure of a detections file against the GT: per-offset calibration
# (RMS of error/sigma), correlation of the normalised errors across offsets,
# and whether sigma_obs predicts the realised divergence beyond the sigmas.
import json, glob, math, sys, os
import numpy as np
data, det = sys.argv[1], sys.argv[2]
gt = {}
for f in glob.glob(os.path.join(data, '*', '*', 'scene_gt_ellipse.json')):
    sid = int(os.path.basename(os.path.dirname(f)))
    for im, lst in json.load(open(f)).items():
        for g in lst:
            if g.get('ellipse') and g.get('Q'):
                gt[(sid, int(im), g['inst_id'])] = g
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
def decode(d, q):
    qx, qy, ql = q; s = 2 * math.exp(d[5]) - 1
    el = ql / s
    return [qx + d[0] * el, qy + d[1] * el, math.exp(d[2]) * el / 2, math.exp(d[3]) * el / 2, math.pi * d[4]]
rng = np.random.default_rng(0)
Z, KL, SO, KS, VIS = [], [], [], [], []
for d in json.load(open(det))['detections']:
    k = (d['scene_id'], d['im_id'], d.get('inst_id'))
    if k not in gt or 'sigma' not in d: continue
    g = gt[k]; q = d['Q']
    e = np.array(d['offsets']) - offsets(g['ellipse'], q)
    e[4] = (e[4] + 0.5) % 1 - 0.5
    sg = np.array(d['sigma'])
    if min(sg) <= 0: continue
    Z.append(e / sg); VIS.append(g['visib_fract'])
    p = decode(d['offsets'], q)
    KL.append(kl(g['ellipse'], p)); SO.append(d.get('sigma_obs', 0))
    # the divergence the sigmas alone imply (what the oracle reports as sigma_obs)
    go = offsets(g['ellipse'], q); ks = []
    for _ in range(32):
        dd = go + sg * rng.standard_normal(6)
        if 2 * math.exp(dd[5]) - 1 > 0: ks.append(kl(g['ellipse'], decode(dd, q)) ** 2)
    KS.append(math.sqrt(np.mean(ks)))
Z = np.array(Z); KL = np.array(KL); SO = np.array(SO); KS = np.array(KS)
np.set_printoptions(precision=2, suppress=True)
print(det, 'n', len(Z))
print('RMS of error/sigma per offset [dx dy da db dth ds]:', np.sqrt((Z ** 2).mean(0)))
print('corr of error/sigma:\n', np.corrcoef(Z.T))
print('corr of |error|/sigma:\n', np.corrcoef(np.abs(Z).T))
print('RMS KL / sigma_obs:', math.sqrt(np.mean((KL / np.maximum(SO, 1e-3)) ** 2)),
      ' RMS KL / (sigma-implied):', math.sqrt(np.mean((KL / KS) ** 2)))
l = np.log(KL + 1e-9)
print('corr(log KL, log sigma_obs) %.3f  corr(log KL, log sigma-implied) %.3f  corr(log sigma_obs, log sigma-implied) %.3f' % (
    np.corrcoef(l, np.log(np.maximum(SO, 1e-9)))[0, 1], np.corrcoef(l, np.log(KS))[0, 1], np.corrcoef(np.log(np.maximum(SO, 1e-9)), np.log(KS))[0, 1]))
# partial: does log sigma_obs explain log KL beyond log sigma-implied?
X = np.c_[np.ones_like(l), np.log(KS)]; r1 = l - X @ np.linalg.lstsq(X, l, rcond=None)[0]
X2 = np.c_[X, np.log(np.maximum(SO, 1e-9))]; r2 = l - X2 @ np.linalg.lstsq(X2, l, rcond=None)[0]
print('var(log KL) %.3f, residual after sigma-implied %.3f, after both %.3f' % (l.var(), r1.var(), r2.var()))
print('median sigma_obs %.4g, median KL %.4g; share of sigma_obs < 1e-3: %.3f' % (np.median(SO), np.median(KL), np.mean(SO < 1e-3)))
