"""Where a campaign's results live on disk: the one home of the result layout's file names.

A campaign directory holds ``campaign.json`` (the expanded campaign), ``runs/<run_id>/``
(``result.json`` plus the run's Parquet tables) and ``index.parquet`` (one row per run); a
study directory adds ``study.json``; ``study all`` writes ``studies.json`` beside the studies.
This module imports nothing heavy, so the reports can read the layout without the runner.
"""

#: The campaign as expanded (points, seeds, kinds).
CAMPAIGN_FILE = "campaign.json"
#: One row per run: parameters, status, metrics.
INDEX_FILE = "index.parquet"
#: A run's metrics, info and status, inside its run directory.
RESULT_FILE = "result.json"
#: The folder of the run directories.
RUNS_DIR = "runs"
#: A study's name and description, beside its campaign files.
STUDY_FILE = "study.json"
#: The list of studies that ``study all`` wrote.
STUDIES_FILE = "studies.json"
