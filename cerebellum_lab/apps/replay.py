"""``cerebellum-lab-replay CASE --out RESULT [--threads N]``: replay a NeMo reference case with this engine
(:mod:`cerebellum_lab.network.nemo_replay`), writing spikes, final v, u and weights."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from pathlib import Path

from cerebellum_lab.errors import FileFormatError
from cerebellum_lab.network.engine import NonFiniteStateError
from cerebellum_lab.network.nemo_replay import INPUT_KEYS, CaseError, replay_case, write_result
from cerebellum_lab.storage.file_checks import read_npz


def _can_create_in(folder: Path) -> bool:
    """Whether a file can be made in ``folder`` now (a probe, made and removed: root passes os.access)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".replay_probe_"):
            return True
    except OSError:
        return False


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; returns the exit code (0 ok, 2 bad input)."""
    from cerebellum_lab.guards.one_line import bad_input_exits

    with bad_input_exits("cerebellum-lab-replay"):  # a path the file system cannot hold: one line too
        return _main(argv)


def _main(argv: Sequence[str] | None) -> int:
    from cerebellum_lab.guards.arguments import OneLineArgumentParser, positive_int
    from cerebellum_lab.network.engine import available_threads
    from cerebellum_lab.runtime.resources import machine_memory_bytes

    parser = OneLineArgumentParser(
        prog="cerebellum-lab-replay",
        description="Replay a NeMo reference case (.npz) with the cerebellum_lab engine.",
    )
    parser.add_argument("case", type=Path, help="the case .npz (format: shared/reference/nemo/README.md)")
    parser.add_argument("--out", type=Path, required=True, help="where to write the result .npz")
    parser.add_argument("--threads", type=positive_int, default=1,
                        help=f"engine threads, 1 … {available_threads()} (the same result on every count)")
    args = parser.parse_args(argv)
    prog = parser.prog
    if args.threads > available_threads():
        parser.error(f"argument --threads: {args.threads} is not allowed; at most {available_threads()} "
                     "(NUMBA_NUM_THREADS)")

    def fail(message: str) -> int:
        print(f"{prog}: error: {message}", file=sys.stderr)
        return 2

    if not args.case.is_file():
        return fail(f"case file {str(args.case)!r} does not exist")
    if not str(args.out).strip() or args.out.is_dir() or str(args.out).endswith(("/", ".")):
        return fail(f"--out={str(args.out)!r}: must be the path of the result file (.npz), not a folder")
    if args.out.suffix != ".npz":
        return fail(f"--out={str(args.out)!r}: must end in .npz (the result is a numpy archive)")
    if not args.out.parent.is_dir():
        return fail(f"--out={str(args.out)!r}: its folder {str(args.out.parent)!r} does not exist")
    if (args.out.exists() or args.out.is_symlink()) and not (args.out.is_file() and not args.out.is_symlink()):
        return fail(f"--out={str(args.out)!r}: exists and is not a regular file (a device, folder or link); "
                    "give a new file")
    if args.out.exists() and args.out.resolve() == args.case.resolve():
        return fail(f"--out={str(args.out)!r}: is the case itself; the result must not overwrite its input")
    if not os.access(args.out.parent, os.W_OK) or not _can_create_in(args.out.parent):
        return fail(f"--out={str(args.out)!r}: its folder {str(args.out.parent)!r} cannot be written")
    try:  # an archive that would unpack beyond half this machine's memory is refused before it is read
        loaded = read_npz(args.case, {}, max_bytes=0.5 * machine_memory_bytes(), only=INPUT_KEYS)
    except FileFormatError as exc:
        return fail(str(exc))
    arrays = {key: loaded[key] for key in INPUT_KEYS if key in loaded}  # the expected outputs are never used
    try:
        result = replay_case(arrays, threads=args.threads)
    except (CaseError, ValueError) as exc:  # ValueError: the engine refuses the case's values (a reward, …)
        return fail(str(exc).splitlines()[0])
    except NonFiniteStateError as exc:
        return fail(f"the case drives the network into a non-finite state: {exc}")
    try:
        write_result(args.out, result)
    except OSError as exc:
        return fail(f"cannot write {str(args.out)!r}: {exc}")
    print(f"{prog}: {args.case.name}: {len(result['final_v'])} neurons, {len(result['final_weight'])} synapses, "
          f"{len(result['spikes'])} spikes; wrote {args.out} (spikes, final_v, final_u, final_weight)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
