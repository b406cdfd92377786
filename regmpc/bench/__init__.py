"""The benchmark runner: a grid of tasks x agents x seeds (:mod:`~regmpc.bench.grid`), one resumable
folder per run (:mod:`~regmpc.bench.run`, :mod:`~regmpc.bench.checkpoint`, :mod:`~regmpc.bench.files`),
and the report over the folders (:mod:`~regmpc.bench.report`). ``regmpc bench`` is its command line."""
