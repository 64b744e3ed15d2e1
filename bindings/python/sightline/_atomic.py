"""Writing a file whole or not at all, the one way the Python side does it (as the C++ side's
``write_file_atomically``): the content goes to a hidden temporary file beside the target, is
flushed to disk, gets the mode a plainly created file would, and is renamed into place; on any
error the temporary file is removed and the target is left as it was."""

import contextlib
import os
import pathlib
import tempfile

__all__ = ["write_atomically", "save_figure_atomically"]


def _umask_mode():
    """The mode a plainly created file gets (mkstemp's files are 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def _replacing(path):
    """Yields a temporary path beside ``path``; renames it onto ``path`` when the block succeeds."""
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_atomically(path, text):
    """Writes ``text`` (str, UTF-8, newlines as given) to ``path`` whole or not at all."""
    with _replacing(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def save_figure_atomically(fig, path, **savefig_args):
    """Saves a matplotlib figure as a PNG at ``path`` whole or not at all."""
    with _replacing(path) as tmp:
        fig.savefig(tmp, format="png", **savefig_args)
