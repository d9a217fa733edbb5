# Experiment only: oracle-like detections whose noise is on the ellipse as a
# whole (centre shift, common scale, aspect, angle; offsets self-consistent),
# reporting the offsets' true marginal stds and sigma_obs = RMS divergence,
# both from 256 draws of the same noise. Not the repo's oracle.
#
#   python3 wholenoise.py DATA SRC OUT
from common import kl, draw_whole as draw, noisy_detections


def sample(e, grow, rng):
    p = draw(e, grow, rng)
    draws = []
    for _ in range(256):
        f = draw(e, grow, rng)
        draws.append((f, kl(e, f)))
    return p, draws


noisy_detections(sample)
