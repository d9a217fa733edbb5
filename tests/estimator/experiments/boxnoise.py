# Experiment only: the oracle's visible boxes with occlusion-dependent noise of
# the offsets' sizes (centre 1% of the diagonal, sides 3%, times 1 + 3 (1 - v)).
import json, glob, math, sys, os, random
data, src, out = sys.argv[1:4]
vis = {}
for f in glob.glob(os.path.join(data, '*', '*', 'scene_gt_ellipse.json')):
    sid = int(os.path.basename(os.path.dirname(f)))
    for im, lst in json.load(open(f)).items():
        for g in lst: vis[(sid, int(im), g['inst_id'])] = g['visib_fract']
dets = json.load(open(src)); rng = random.Random(5)
for d in dets['detections']:
    grow = 1 + 3 * (1 - vis[(d['scene_id'], d['im_id'], d['inst_id'])])
    x, y, w, h = d['bbox']; diag = math.hypot(w, h)
    cx = x + w / 2 + 0.01 * grow * diag * rng.gauss(0, 1)
    cy = y + h / 2 + 0.01 * grow * diag * rng.gauss(0, 1)
    w2 = w * math.exp(0.03 * grow * rng.gauss(0, 1)); h2 = h * math.exp(0.03 * grow * rng.gauss(0, 1))
    d['bbox'] = [cx - w2 / 2, cy - h2 / 2, w2, h2]
json.dump(dets, open(out, 'w'))
