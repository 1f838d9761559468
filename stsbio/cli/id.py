"""``stsbio id MODEL COORDS.mot [--loads LOADS.xml] --out OUT.sto``: inverse dynamics."""
from __future__ import annotations

import warnings


def add_parser(sub) -> None:
    p = sub.add_parser("id", help="inverse dynamics of a motion with external loads",
                       description="Generalized forces (joint moments) of a coordinates "
                       "table under external loads (ExternalLoads .xml), as OpenSim's "
                       "InverseDynamicsTool: labels <coordinate>_moment / _force.")
    p.add_argument("model", help=".osim file or the name of a shipped model")
    p.add_argument("coordinates", help="coordinates .mot/.sto (e.g. from stsbio ik)")
    p.add_argument("--loads", help="ExternalLoads .xml (it names its GRF data file)")
    p.add_argument("--out", required=True, help="output generalized forces (.sto)")
    p.add_argument("--lowpass", type=float, default=6.0,
                   help="low-pass cutoff for the coordinates in Hz (default 6; "
                   "negative: no filtering, as OpenSim's -1)")
    p.add_argument("--start", type=float, help="first time (s)")
    p.add_argument("--end", type=float, help="last time (s)")


def run(args) -> int:
    from ..compile import compile_model
    from ..io.errors import DataFileWarning
    from ..io.external_loads import read_external_loads
    from ..io.storage import read_storage
    from ..inverse.inverse_dynamics_tool import run_inverse_dynamics, write_generalized_forces
    from ..models import resolve_model_path
    from ..osim import read_osim

    model = compile_model(read_osim(resolve_model_path(args.model)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataFileWarning)
        coords = read_storage(args.coordinates)
        loads = read_external_loads(args.loads) if args.loads else None
        t = coords.index.to_numpy()
        time_range = None
        if args.start is not None or args.end is not None:
            time_range = (t[0] if args.start is None else args.start,
                          t[-1] if args.end is None else args.end)
        table = run_inverse_dynamics(model, coords, loads,
                                     lowpass_cutoff=args.lowpass if args.lowpass >= 0 else None,
                                     time_range=time_range)
    for w in caught:
        print(f"stsbio id: warning: {w.message}")
    out = write_generalized_forces(args.out, table)
    peak = table.abs().max()
    top = peak.sort_values(ascending=False).index[:3]
    print(f"{len(table)} frames; largest peaks: " +
          ", ".join(f"{c} {peak[c]:.1f}" for c in top))
    print(f"wrote {out}")
    return 0
