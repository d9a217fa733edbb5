# Experiment only: wholenoise.py's whole-ellipse noise scaled by a
# per-detection quality factor q (log-normal, E[q^2] = 1). The offsets' stds
# reported are the true marginals over q (256 draws, q redrawn each time);
# sigma_obs = RMS divergence at this detection's own q, so only sigma_obs
# knows q. Not the repo's oracle.
#
#   python3 qualnoise.py DATA SRC OUT
import math
from common import kl, draw_whole, noisy_detections


def draw(e, grow0, rng, qf=None):
    # The whole-ellipse noise scaled by a per-detection quality factor qf
    # (drawn here when not given).
    qf = qf if qf is not None else math.exp(0.5 * rng.standard_normal() - 0.25)
    return draw_whole(e, grow0 * qf, rng)


def sample(e, grow, rng):
    qf = math.exp(0.5 * rng.standard_normal() - 0.25); p = draw(e, grow, rng, qf)
    draws = []
    for _ in range(256):
        f = draw(e, grow, rng); draws.append((f, kl(e, draw(e, grow, rng, qf))))
    return p, draws


noisy_detections(sample)
