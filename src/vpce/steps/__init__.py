"""The workflow's steps: one module per rule file, the only code that reads and writes
results. A step imports the heavy libraries only it uses (matplotlib, scipy.stats,
pybullet, scikit-learn's estimators) inside its function, so that a small job does not pay
for its module's other steps: a job's imports were most of a small job's time
(`benchmarks/job_seconds.py`, `benchmarks/bench_startup.py`); `tests/test_layers.py`
checks that the modules behind the many small jobs load none of them."""
