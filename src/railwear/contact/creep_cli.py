"""``railwear creep``: creep forces of one contact patch, or its creep curves for all methods.

    railwear creep --a-mm A --b-mm B --fn-n FN --g-pa G --nu NU --mu MU --xi XI --eta ETA
        --phi-per-m PHI --method linear|fastsim|fastsim-elliptic|fastrip|polach
        [--grid NX NY] [--json]
    railwear creep --curve xi|eta|phi ... --plot FILE.png

Output in the contact-plane axes (x rolling direction, a along x, b along y) and Kalker's sign
convention (force on the wheel, opposing the slip): ``{"Fx_N", "Fy_N", "Mz_Nm", "tgamma_N",
"inputs": {...}}``; T-gamma = |Fx xi| + |Fy eta| (railwear.contact.wear.tgamma).
"""

from __future__ import annotations

import json
import sys

import numpy as np

from railwear.contact.kalker import check_patch, kalker_coefficients
from railwear.contact.wear import METHODS, creep_forces, creep_forces_many, tgamma
from railwear.conventions import STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS_PA
from railwear.errors import InputError, require_range
from railwear.provenance import provenance


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "creep",
        help="creep forces of one contact patch (linear, FASTSIM, FaStrip, Polach)",
        description="Creep forces on the wheel for one Hertz patch, in the contact-plane axes "
        "(x rolling direction) and Kalker's sign convention (forces oppose the slip).",
    )
    p.add_argument("--a-mm", type=float, required=True,
                   help="semi-axis in the rolling direction [mm]")
    p.add_argument("--b-mm", type=float, required=True, help="lateral semi-axis [mm]")
    p.add_argument("--fn-n", type=float, required=True, help="normal force [N]")
    p.add_argument("--g-pa", type=float, default=STEEL_SHEAR_MODULUS_PA,
                   help=f"shear modulus [Pa] (steel: {STEEL_SHEAR_MODULUS_PA:.4g})")
    p.add_argument("--nu", type=float, default=STEEL_POISSON_RATIO,
                   help=f"Poisson's ratio ({STEEL_POISSON_RATIO})")
    p.add_argument("--mu", type=float, default=0.3, help="coefficient of friction (0.3)")
    p.add_argument("--xi", type=float, default=0.0, help="longitudinal creepage [-]")
    p.add_argument("--eta", type=float, default=0.0, help="lateral creepage [-]")
    p.add_argument("--phi-per-m", type=float, default=0.0, help="spin creepage [1/m]")
    p.add_argument("--method", default="fastrip", help=f"one of {', '.join(METHODS)} "
                   "(fastrip)")
    p.add_argument("--grid", type=int, nargs=2, metavar=("NX", "NY"), default=(20, 20),
                   help="FASTSIM/FaStrip grid (20 20)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--curve", choices=("xi", "eta", "phi"),
                   help="sweep this creepage (others held) for all methods; needs --plot")
    p.add_argument("--curve-max", type=float, default=None,
                   help="largest creepage of the sweep (default: 4 x mu Fn / linear stiffness)")
    p.add_argument("--plot", metavar="FILE.png", help="write the creep curves to this file")
    p.set_defaults(func=run)


def _inputs(args) -> dict:
    a_mm = require_range("--a-mm", args.a_mm, 0.0, 500.0, "mm", lo_open=True)
    b_mm = require_range("--b-mm", args.b_mm, 0.0, 500.0, "mm", lo_open=True)
    fn = require_range("--fn-n", args.fn_n, 0.0, None, "N")
    g = require_range("--g-pa", args.g_pa, 0.0, None, "Pa", lo_open=True,
                      hint="steel is about 8e10 Pa")
    nu = require_range("--nu", args.nu, 0.0, 0.5)
    mu = require_range("--mu", args.mu, 0.0, None, lo_open=True)
    xi = require_range("--xi", args.xi)
    eta = require_range("--eta", args.eta)
    phi = require_range("--phi-per-m", args.phi_per_m, unit="1/m")
    nx, ny = args.grid
    require_range("--grid NX", nx, 1, 1000)
    require_range("--grid NY", ny, 1, 1000)
    if args.method not in METHODS:
        raise InputError(f"--method: {args.method!r} is not one of "
                         f"{', '.join(map(repr, METHODS))}")
    check_patch(a_mm * 1e-3, b_mm * 1e-3, fn, g, nu, mu, xi, eta, phi, nx, ny)
    return dict(a_mm=a_mm, b_mm=b_mm, a_m=a_mm * 1e-3, b_m=b_mm * 1e-3, fn_n=fn, g_pa=g,
                nu=nu, mu=mu, xi=xi, eta=eta, phi_per_m=phi, method=args.method, nx=int(nx),
                ny=int(ny))


def run(args) -> int:
    inp = _inputs(args)
    if args.curve:
        return _run_curve(args, inp)
    if args.plot:
        raise InputError("--plot: needs --curve xi|eta|phi")
    fx, fy, mz = creep_forces(inp["method"], inp["a_m"], inp["b_m"], inp["fn_n"], inp["g_pa"],
                              inp["nu"], inp["mu"], inp["xi"], inp["eta"], inp["phi_per_m"],
                              nx=inp["nx"], ny=inp["ny"])
    tg = tgamma(fx, fy, inp["xi"], inp["eta"])
    out = {"Fx_N": fx, "Fy_N": fy, "Mz_Nm": mz, "tgamma_N": tg, "inputs": inp,
           "provenance": provenance(inp)}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"method {inp['method']}  (contact-plane axes, force on the wheel)")
        print(f"Fx = {fx:.6g} N\nFy = {fy:.6g} N\nMz = {mz:.6g} N m\nT-gamma = {tg:.6g} N")
    return 0


def _run_curve(args, inp) -> int:
    if not args.plot:
        raise InputError("--curve: needs --plot FILE.png")
    a, b, fn, g, nu, mu = (inp[k] for k in ("a_m", "b_m", "fn_n", "g_pa", "nu", "mu"))
    c11, c22, c23, _ = kalker_coefficients(a / b, nu)
    c = np.sqrt(a * b)
    char = {"xi": mu * fn / (g * c * c * c11), "eta": mu * fn / (g * c * c * c22),
            "phi": mu * fn / (g * c**3 * c23)}[args.curve]
    top = args.curve_max if args.curve_max is not None else 4.0 * char
    top = require_range("--curve-max", top, 0.0, None, lo_open=True)
    sweep = np.linspace(-top, top, 121)
    base = {"xi": inp["xi"], "eta": inp["eta"], "phi": inp["phi_per_m"]}
    cre = {k: np.full(sweep.size, v) for k, v in base.items()}
    cre[args.curve] = sweep
    curves = {}
    for meth in METHODS:
        fx, fy, mz = creep_forces_many(meth, a, b, fn, g, nu, mu, cre["xi"], cre["eta"],
                                       cre["phi"], nx=inp["nx"], ny=inp["ny"])
        curves[meth] = (fx, fy, mz)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    unit = "1/m" if args.curve == "phi" else "-"
    for meth, (fx, fy, mz) in curves.items():
        style = "--" if meth == "linear" else "-"
        axes[0].plot(sweep, fx / (mu * fn), style, label=meth)
        axes[1].plot(sweep, fy / (mu * fn), style, label=meth)
        axes[2].plot(sweep, mz, style, label=meth)
    for ax, name in zip(axes, ("Fx / (mu Fn)", "Fy / (mu Fn)", "Mz [N m]"), strict=True):
        ax.set_xlabel(f"{args.curve} [{unit}]")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    for ax in axes[:2]:
        ax.set_ylim(-1.3, 1.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"creep curves: a = {a * 1e3:g} mm, b = {b * 1e3:g} mm, Fn = {fn:g} N, "
                 f"mu = {mu:g} (force on the wheel, Kalker's signs)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)
    plt.close(fig)
    if args.json:
        print(json.dumps({"curve": args.curve, "creepage": sweep.tolist(),
                          "methods": {m: {"Fx_N": v[0].tolist(), "Fy_N": v[1].tolist(),
                                          "Mz_Nm": v[2].tolist()} for m, v in curves.items()},
                          "inputs": inp, "plot": args.plot}))
    else:
        print(f"creep curves of {len(curves)} methods over {args.curve} in "
              f"[{-top:.4g}, {top:.4g}] {unit} written to {args.plot}", file=sys.stdout)
    return 0
