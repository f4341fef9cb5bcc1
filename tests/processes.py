"""Child processes of a running command, read from Linux's /proc (the interrupt tests)."""

from pathlib import Path


def child_pids(pid: int) -> list[int]:
    """The direct children of process `pid` (of its main thread, which starts them here)."""
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def alive(pids) -> dict[int, bytes]:
    """{pid: the start of its command line} of those of `pids` that still exist."""
    return {c: Path(f"/proc/{c}/cmdline").read_bytes().replace(b"\0", b" ")[:120] for c in pids
            if Path(f"/proc/{c}").exists()}
