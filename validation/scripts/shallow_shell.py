"""Run: python3 validation/scripts/shallow_shell.py roof|panel [N ...] | --check
(needs numpy, scipy and scikit-fem: `pip install scikit-fem`; docs/quasistatic.md).

Independent solutions of two shallow shells under a central point load, to compare the
shell's defaults with:

* `roof`: the hinged cylindrical roof of `curved::hinged_roof_snap_through` (Sabir & Lock
  1972; Sze, Liu & Lo 2004: R = 2540, L = 508, theta = +-0.1 rad, t = 12.7, E = 3102.75,
  nu = 0.3, straight edges hinged, curved edges free): its first limit point.
* `panel`: the same material, thickness and plan (508 x 508) curved as a sphere of
  radius 2540, all four edges hinged (`unseen::spherical_panel_point_load`): the centre
  deflection at P = 1000, 2000, 3000 and the first limit point.

Each is a Marguerre shallow shell over its plan with the initial height z0 (cylinder:
sqrt(R^2 - y^2), sphere: sqrt(R^2 - x^2 - y^2), up to a constant; the rises are one and
two thicknesses, so the shallow-shell approximation errs by O((rise/span)^2)); Kirchhoff
bending, no transverse shear:

    eps   = sym grad u + (grad(w + z0) (x) grad(w + z0) - grad z0 (x) grad z0) / 2
    kappa = grad grad w
    Pi    = int  (E t / (1 - nu^2)) / 2 eps : C eps + D / 2 kappa : C kappa  dA  - P w(0)

with C e = (1 - nu) e + nu tr(e) I and D = E t^3 / (12 (1 - nu^2)). A hinged edge holds
u and w (the derivatives of w across it are free). Conforming elements: C1 Argyris
quintics for w, P2 for u, on N x N squares cut into triangles. The centre deflection W is
prescribed (displacement control passes the load maximum) and the load P is the reaction
there; Newton at each W. The limit point is the maximum of the quartic through the five
samples around the largest P (0.25 apart in W near the top); the deflection at a given
load is found by the secant method on W.

`--check` (run by .ci/run): the flat simply supported square plate under a central load
first (Kirchhoff: w = 0.01160 P a^2 / D, Timoshenko & Woinowsky-Krieger, table 23), then
both shells at N = 8 and 16; exits 1 unless the plate is within 0.5 %, the two meshes
agree within 0.5 % and N = 16 reproduces the values recorded in validation/src/curved.rs
(`SHALLOW_SHELL_LIMIT`, from N = 16) and validation/src/unseen.rs
(`SPHERICAL_PANEL_SHALLOW_SHELL`, from N = 32) within 0.1 %. Measured: the roof's limit
2235.95 / 2235.19 / 2234.96 at W 10.738 / 10.744 / 10.745 on N = 8 / 16 / 32; the panel's
W at P = 1000, 2000, 3000 and its limit load 1.6874, 3.7710, 6.6178, 4041.23 (N = 8),
1.6911, 3.7788, 6.6312, 4038.29 (16), 1.6919, 3.7804, 6.6337, 4038.04 (32).
"""
import re
import sys
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import (Basis, BilinearForm, ElementTriArgyris, ElementTriP2, ElementVector,
                   LinearForm, MeshTri, asm)

R, L, TH, T = 2540.0, 508.0, 0.1, 12.7
E, NU = 3102.75, 0.3
A_T = E * T / (1 - NU**2)
D = E * T**3 / (12 * (1 - NU**2))
W_S4R, P_S4R = 11.293, 0.7421 * 3000.0  # the S4R sample the validation row compares with


def law(e):
    """C e = (1 - nu) e + nu tr(e) I on a field of 2 x 2 tensors."""
    tr = e[0, 0] + e[1, 1]
    out = (1 - NU) * e
    out[0, 0] = out[0, 0] + NU * tr
    out[1, 1] = out[1, 1] + NU * tr
    return out


def sym(a):
    return 0.5 * (a + np.einsum('ij...->ji...', a))


def outer(p, q):
    return np.einsum('i...,j...->ij...', p, q)


def ddot(p, q):
    return np.einsum('ij...,ij...', p, q)


class Shell:
    """The discrete shallow shell over a rectangle `[-a, a] x [-b, b]` with height
    `z0(y)` (`radius = None`: flat), edges `y = +-b` hinged, and `x = +-a` hinged too
    when `all_edges` (else free)."""

    def __init__(self, n, a, b, height_grad, all_edges=False):
        n += n % 2  # a vertex at the centre
        self.height_grad = height_grad
        mesh = MeshTri.init_tensor(np.linspace(-a, a, n + 1), np.linspace(-b, b, n + 1))
        self.bw = Basis(mesh, ElementTriArgyris(), intorder=10)
        self.bu = Basis(mesh, ElementVector(ElementTriP2()), intorder=10)
        self.nu_, self.nw = self.bu.N, self.bw.N
        on_y = lambda x: np.isclose(np.abs(x[1]), b)  # the straight edges y = +-b
        on_x = lambda x: np.isclose(np.abs(x[0]), a)
        held = [(on_y, ['u', 'u_x', 'u_xx'])] + ([(on_x, ['u', 'u_y', 'u_yy'])] if all_edges else [])
        # a held edge: u = 0, and w = 0 along it (its value and derivatives along the edge)
        fixed_u = [self.bu.get_dofs(f).all() for f, _ in held]
        fixed_w = [self.bw.get_dofs(f).all(along) + self.nu_ for f, along in held]
        centre_v = int(np.argmin(np.linalg.norm(mesh.p, axis=0)))
        self.centre = int(self.bw.nodal_dofs[0, centre_v]) + self.nu_
        fixed = np.concatenate([*fixed_u, *fixed_w, [self.centre]])
        self.free = np.setdiff1d(np.arange(self.nu_ + self.nw), np.unique(fixed))
        self.x = np.zeros(self.nu_ + self.nw)

    def z0_grad(self, p):
        if self.height_grad is None:
            return np.zeros_like(p)
        return self.height_grad(p)

    def assemble(self, x):
        uu = self.bu.interpolate(x[:self.nu_])
        ww = self.bw.interpolate(x[self.nu_:])
        shell = self

        def state(w):
            gz = shell.z0_grad(w.x)
            g = w['gw'] + gz
            eps = w['eu'] + 0.5 * (outer(g, g) - outer(gz, gz))
            return g, A_T * law(eps)

        @LinearForm
        def r_u(v, w):
            _, n = state(w)
            return ddot(n, sym(v.grad))

        @LinearForm
        def r_w(z, w):
            g, n = state(w)
            return np.einsum('ij...,j...,i...', n, g, z.grad) + ddot(D * law(w['hw']), z.hess)

        @BilinearForm
        def k_uu(du, v, w):
            return A_T * ddot(law(sym(du.grad)), sym(v.grad))

        @BilinearForm
        def k_uw(dw, v, w):
            g, _ = state(w)
            return A_T * ddot(law(sym(outer(g, dw.grad))), sym(v.grad))

        @BilinearForm
        def k_ww(dw, z, w):
            g, n = state(w)
            membrane = A_T * ddot(law(sym(outer(g, dw.grad))), sym(outer(g, z.grad)))
            geometric = np.einsum('ij...,i...,j...', n, dw.grad, z.grad)
            return membrane + geometric + D * ddot(law(dw.hess), z.hess)

        p = dict(eu=sym(uu.grad), gw=ww.grad, hw=ww.hess)
        res = np.concatenate([asm(r_u, self.bu, **p), asm(r_w, self.bw, **p)])
        kuw = asm(k_uw, self.bw, self.bu, **p)  # rows: in-plane tests, columns: w trials
        k = sp.bmat([[asm(k_uu, self.bu, **p), kuw], [kuw.T, asm(k_ww, self.bw, **p)]])
        return res, k.tocsr()

    def load_at(self, w_centre):
        """Equilibrium with the centre deflected by `w_centre` downward: the load P."""
        x = self.x.copy()
        x[self.centre] = -w_centre
        for it in range(40):
            res, k = self.assemble(x)
            r = res[self.free]
            if it == 0:
                # the scale: every nodal force, the reactions of the held DOFs included
                scale = max(np.linalg.norm(res), 1e-30)
            if np.linalg.norm(r) <= 1e-11 * scale:
                break
            x[self.free] += spla.spsolve(k[self.free][:, self.free].tocsc(), -r)
        else:
            raise RuntimeError(f"Newton did not converge at W = {w_centre}")
        self.x = x
        return -res[self.centre]


def cylinder_grad(radius):
    """Gradient of the height z0(y) = sqrt(radius^2 - y^2) (+ const): a cylinder along x."""
    return lambda p: np.array([0.0 * p[1], -p[1] / np.sqrt(radius**2 - p[1]**2)])


def sphere_grad(radius):
    """Gradient of the height z0 = sqrt(radius^2 - x^2 - y^2) (+ const): a sphere."""
    return lambda p: -p / np.sqrt(radius**2 - p[0]**2 - p[1]**2)


def plate_coefficient(n):
    """w D / (P a^2) of the simply supported square plate (side a) under a central load."""
    a = 100.0
    shell = Shell(n, a / 2, a / 2, None, all_edges=True)
    w = 1e-6 * a  # linear range
    return w * D / (shell.load_at(w) * a**2)


PANEL_LOADS = (1000.0, 2000.0, 3000.0)


def limit_of(path):
    """(P, W) at the maximum of the quartic through the five samples around the largest P."""
    arr = np.array(path)
    k = int(np.argmax(arr[:, 1]))
    if k < 2 or k + 2 >= len(arr):
        raise RuntimeError("the maximum is not inside the sampled path")
    c = np.polyfit(arr[k - 2:k + 3, 0], arr[k - 2:k + 3, 1], 4)
    fine = np.linspace(arr[k - 1, 0], arr[k + 1, 0], 4001)
    j = int(np.argmax(np.polyval(c, fine)))
    return float(np.polyval(c, fine[j])), float(fine[j])


def panel(n, verbose=False):
    """W at the loads of PANEL_LOADS, then (P_limit, W_limit), of the spherical panel."""
    shell = Shell(n, L / 2, L / 2, sphere_grad(R), all_edges=True)
    path, states = [(0.0, 0.0)], [shell.x.copy()]
    for w in list(np.arange(1.0, 12.0, 1.0)) + list(np.arange(12.0, 17.01, 0.25)):
        path.append((w, shell.load_at(w)))
        states.append(shell.x.copy())
        if verbose:
            print(f"  W {w:7.3f}  P {path[-1][1]:10.4f}", flush=True)
    p_lim, w_lim = limit_of(path)
    out = []
    for target in PANEL_LOADS:
        k = next(i for i, q in enumerate(path) if q[1] >= target)
        (w0, p0), (w1, p1) = path[k - 1], path[k]
        shell.x = states[k].copy()  # start from the path's state there
        for _ in range(30):  # secant on the rising branch, from the bracketing samples
            w2 = w1 + (target - p1) * (w1 - w0) / (p1 - p0)
            w0, p0, w1, p1 = w1, p1, w2, shell.load_at(w2)
            if abs(p1 - target) < 1e-9 * target:
                break
        out.append(w1)
    return out + [p_lim, w_lim]


def roof(n, verbose=False):
    """(P_limit, W_limit, P at the S4R sample's W) of the roof on N x N squares."""
    shell = Shell(n, L / 2, R * np.sin(TH), cylinder_grad(R))
    path = [(0.0, 0.0)]
    for w in list(np.arange(1.0, 9.0, 1.0)) + list(np.arange(9.0, 12.51, 0.25)):
        path.append((w, shell.load_at(w)))
        if verbose:
            print(f"  W {w:7.3f}  P {path[-1][1]:10.4f}", flush=True)
    p_lim, w_lim = limit_of(path)
    return [p_lim, w_lim, shell.load_at(W_S4R)]


def recorded(file, name, count):
    """The numbers of `pub const NAME: ... = (..)` or `[..]` in validation/src/FILE."""
    src = (Path(__file__).resolve().parents[1] / "src" / file).read_text()
    m = re.search(name + r":[^=]*=\s*[\(\[]([^\)\]]*)[\)\]]", src)
    if m is None:
        raise RuntimeError(f"{name} not found in validation/src/{file}")
    values = [float(v) for v in m.group(1).replace("_", "").split(",") if v.strip()]
    if len(values) != count:
        raise RuntimeError(f"{name}: {len(values)} values, expected {count}")
    return values


def show(case, n, v):
    if case == "roof":
        print(f"roof N = {n}: P_limit {v[0]:.2f} at W {v[1]:.4f} (S4R sample P {P_S4R:.1f} at "
              f"W {W_S4R}: W {100 * (v[1] / W_S4R - 1):+.2f} %); P at W = {W_S4R}: {v[2]:.2f} "
              f"({100 * (v[2] / P_S4R - 1):+.2f} % from the sample)", flush=True)
    else:
        ws = ", ".join(f"W {w:.4f} at P {p:.0f}" for w, p in zip(v, PANEL_LOADS))
        print(f"panel N = {n}: {ws}; P_limit {v[3]:.2f} at W {v[4]:.4f}", flush=True)


def main(args):
    if "--check" in args:
        ok = True
        c = plate_coefficient(8)
        err = c / 0.01160 - 1
        print(f"SSSS plate, central load: w D/(P a^2) = {c:.6f} (0.01160: {100 * err:+.3f} %)")
        ok &= abs(err) < 5e-3
        for case, run, file, name, keep in [
            ("roof", roof, "curved.rs", "SHALLOW_SHELL_LIMIT", 2),
            ("panel", panel, "unseen.rs", "SPHERICAL_PANEL_SHALLOW_SHELL", 4),
        ]:
            coarse, fine = run(8), run(16)
            show(case, 8, coarse)
            show(case, 16, fine)
            rec = recorded(file, name, keep)
            print(f"  recorded in {file}: {rec}")
            ok &= all(abs(a / b - 1) < 5e-3 for a, b in zip(coarse[:keep], fine[:keep]))
            ok &= all(abs(a / b - 1) < 1e-3 for a, b in zip(fine[:keep], rec))
        print("check passed" if ok else "check FAILED")
        sys.exit(0 if ok else 1)
    if not args or args[0] not in ("roof", "panel"):
        sys.exit(__doc__)
    run = roof if args[0] == "roof" else panel
    for n in [int(a) for a in args[1:]] or [16]:
        show(args[0], n, run(n, verbose=True))


if __name__ == "__main__":
    main(sys.argv[1:])
