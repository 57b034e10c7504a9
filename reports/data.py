"""Read stored results: a campaign directory or a study directory of campaigns."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import pandas as pd

from sinsalign.errors import InputError
from testbed.campaigns.storage import (CAMPAIGN_FILE, INDEX_FILE, RESULT_FILE, RUNS_DIR,
                                       STUDIES_FILE, STUDY_FILE)



@dataclass
class CampaignData:
    """One stored campaign: its spec, index and per-run files."""

    path: Path

    @cached_property
    def meta(self):
        return json.loads((self.path / CAMPAIGN_FILE).read_text())

    @property
    def spec(self):
        return self.meta["campaign"]

    @property
    def kind(self):
        return self.spec["kind"]

    @cached_property
    def index(self):
        path = self.path / INDEX_FILE
        if not path.exists():
            raise InputError(f"{self.path}: no {INDEX_FILE}; run the campaign first")
        return pd.read_parquet(path)

    @property
    def ok(self):
        """Index rows of the successful runs."""
        idx = self.index
        return idx[idx["status"] == "ok"] if len(idx) else idx

    def table(self, run_id, name):
        return pd.read_parquet(self.path / RUNS_DIR / run_id / f"{name}.parquet")

    def result(self, run_id):
        return json.loads((self.path / RUNS_DIR / run_id / RESULT_FILE).read_text())


def load(directory):
    """(title, provenance dict, [CampaignData]) of a study or campaign directory."""
    d = Path(directory)
    if (d / STUDY_FILE).exists():
        study = json.loads((d / STUDY_FILE).read_text())
        size = "quick size" if study.get("quick") else "full size"
        return (f"{study['title']} ({size})", study,
                [CampaignData(d / name) for name in study["campaigns"]])
    if (d / CAMPAIGN_FILE).exists():
        data = CampaignData(d)
        return f"Campaign {data.spec['name']}", data.meta, [data]
    raise InputError(f"{d} is neither a study nor a campaign directory "
                     f"(no {STUDY_FILE}, {CAMPAIGN_FILE} or {STUDIES_FILE})")


def study_dirs(directory):
    """The study directories of a ``study all`` directory, in order (empty if it is not one)."""
    d = Path(directory)
    if not (d / STUDIES_FILE).exists():
        return []
    return [d / name for name in json.loads((d / STUDIES_FILE).read_text())["studies"]]
