"""The operator's mode on disk, so that it survives a restart of the controller.

One small JSON file, replaced atomically (written beside it, flushed, then renamed), so a
crash or a power cut leaves the old mode or the new one, never half a file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import tempfile

from applicator_control.errors import ConfigurationError, UnknownNameError
from applicator_control.operator_modes import Mode, parse_mode


def load_mode(path: Path) -> Mode | None:
    """The mode saved at `path`, None when there is no file; ConfigurationError when the
    file cannot be read as a saved mode."""
    try:
        text = path.read_text(encoding='utf-8')
    except FileNotFoundError:
        return None
    except OSError as error:
        raise ConfigurationError(f'cannot read the mode state file {path}: {error}') from None
    try:
        return parse_mode(json.loads(text)['mode'])
    except (ValueError, KeyError, TypeError, UnknownNameError) as error:
        raise ConfigurationError(
            f'mode state file {path} is not a saved mode ({error}); delete it or fix it'
        ) from None


def save_mode(path: Path, mode: Mode, request_id: int = 0) -> None:
    """Replace the file at `path` with `mode`, atomically; OSError when it cannot."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(prefix=f'.{path.name}.', dir=path.parent)
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as file:
            json.dump({'mode': mode.value, 'request_id': request_id}, file)
            file.write('\n')
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)
