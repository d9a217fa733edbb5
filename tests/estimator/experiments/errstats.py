# Error structure of a detections file against the GT: per-offset calibration
# (RMS of error/sigma), correlation of the normalised errors across offsets,
# and whether sigma_obs predicts the realised divergence beyond the sigmas.
import json, glob, math, sys, os
import numpy as np
from common import load_gt, offsets, cov, kl, decode
data, det = sys.argv[1], sys.argv[2]
gt = load_gt(data)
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
