"""A simulated drive with known truth (three laps), its segments and their record file,
for the shift report's tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from applicator_control.treatment_record.geopackage import TreatmentRecord
from applicator_control.treatment_record.simulated_drive import TreatmentDrive, record_drive


@pytest.fixture(scope='module')
def drive() -> TreatmentDrive:
    return TreatmentDrive(1_766_300_000.0, laps=3)


@pytest.fixture(scope='module')
def records(drive):
    return record_drive(drive)


@pytest.fixture
def shift_file(drive, records, tmp_path: Path) -> Path:
    """The segments written to `shift.gpkg` in the test's tmp directory, as one run."""
    path = tmp_path / 'shift.gpkg'
    with TreatmentRecord(path) as file:
        run = file.start_run(drive.t0, {})
        for r in records:
            file.append(r, run)
    return path
