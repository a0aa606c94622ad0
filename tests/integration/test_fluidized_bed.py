"""A bed fluidized above minimum fluidization, through the real processes with the fv gas
solver (issue 5): the pressure drop across the domain, less the gas's own hydrostatic
head, must equal the buoyant weight of the bed over the cross-section (docs/models/gas.md, bed weight).

Usage: test_fluidized_bed.py [END_TIME] [TOLERANCE] [DEM_BACKEND]. The CI version runs 0.3 s and
averages over 0.1-0.3 s: the bubbling bed's pressure drop fluctuates with a standard
deviation of about 20 % of its mean and a period of ~0.05 s, so ~4 independent periods
give a standard error near 10 %, and the CI tolerance is 15 % (1.5 standard errors: a
wrong momentum coupling, e.g. a missing 1/eps or a sign, is off by far more). The benchmark
script bench/run-coupled-verification.sh runs 1.2 s for the issue's 3 %."""
import math
import os
import sys

import harness as h

end = float(sys.argv[1]) if len(sys.argv) > 1 else 0.3
tol = float(sys.argv[2]) if len(sys.argv) > 2 else 0.15
cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "fluidized-bed.yaml")
out = h.tmpdir("fluid")
# Third argument: a dem.backend name (liggghts: through LIGGGHTS).
p = h.start_run(cfg, out, f"run.end_time={end}", "run.output_interval=0.002",
                *h.dem_backend(*sys.argv[3:4]))
log, _ = p.communicate(timeout=3600)
print(log[-2000:])
h.check(p.returncode == 0, "fluidized-bed run exited 0")
import h5py
import numpy as np
rho_g, rho_p, g, d = 1.2041, 1500.0, 9.81, 1.75e-3
n = 16 * 16 * 20
area, height, hz = 0.028 ** 2, 0.21, 0.007
weight = n * rho_p * math.pi * d ** 3 / 6 * g * (1 - rho_g / rho_p) / area
with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
    t = f["frames/time"][:]
    gp = f["fields/pressure_gradient"][:, :, :, :, 2]  # [T, nz, ny, nx]
dp = -(gp.mean(axis=(2, 3)) * hz).sum(axis=1) - rho_g * g * height
window = t > min(0.1, end / 3)
mean, std = dp[window].mean(), dp[window].std()
print(f"pressure drop {mean:.1f} Pa (std {std:.1f}) over t > {t[window][0]:.3f} s; "
      f"bed weight / area {weight:.1f} Pa; error {100 * abs(mean - weight) / weight:.2f} %")
h.check(abs(mean - weight) < tol * weight,
        f"fluidized: pressure drop equals bed weight over area within {100 * tol:.0f} %")
with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
    o, c = f["frames/offset"][-1], f["frames/count"][-1]
    z = f["particles/position"][o:o + c, 2]
h.check(z.max() > 0.035 + 1e-9, f"the bed expanded (highest pellet at {1000 * z.max():.1f} mm, "
        "packed height 35 mm)")
