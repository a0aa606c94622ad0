"""The drying model's own wet bulb of water in air (docs/models/drying.md), for tests.

h (T_g - T_s) = L(T_s) k_m (M_w / R) (p_sat(T_s) / T_s - p_v / T_g) with Nu = Sh (h/k_m =
k/D at the film temperature): the property fits of drying-node/src/properties.cpp (Antoine,
the latent-heat fit, Marrero & Mason diffusivity, White's conductivity). With Nu = Sh the wet
bulb is the lowest the model gives: Gunn and Ranz-Marshall have Nu/Sh = (Pr/Sc)^(1/3) > 1
at high Re (Pr 0.71 > Sc 0.6), which puts it up to ~0.6 K higher (60 degC dry air: 292.30 K
here, 292.87 K at high Re). Works on numbers and numpy arrays alike."""
import numpy as np

P_ATM = 101325.0
M_W, M_AIR, R_GAS = 18.01528e-3, 28.9647e-3, 8.314462618


def k_air(t):
    r = t / 273.15
    return 0.0241 * r * np.sqrt(r) * (273.15 + 194.0) / (t + 194.0)


def d_water(t):
    return 1.87e-10 * t ** 2.072


def p_sat(t):
    return 10.0 ** (10.19621 - 1730.63 / (t - 39.724))


def latent(t):
    c = t - 273.15
    return 2.50039e6 + c * (-2368.3 + c * (0.431 - 0.01131 * c))


def p_vapour(y):
    x = (y / M_W) / (y / M_W + (1.0 - y) / M_AIR)
    return x * P_ATM


def wet_bulb(tg, y):
    tg = np.asarray(tg, dtype=float)
    pv = p_vapour(np.asarray(y, dtype=float))
    lo = np.full(np.shape(tg), 200.0)
    hi = np.array(tg, dtype=float)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        tf = 0.5 * (mid + tg)
        res = k_air(tf) * (tg - mid) - latent(mid) * d_water(tf) * M_W / R_GAS * (
            p_sat(mid) / mid - pv / tg)
        up = res > 0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    out = 0.5 * (lo + hi)
    return float(out) if out.ndim == 0 else out
