"""The benchmarks behind ``scripts/bench.py``: env throughput (``env``), training throughput, time to
quality and cost as the world grows (``train``), the profiler (``profiler``), the overlap raster's
accuracy (``overlap``) and the FLOP table (``flops``); ``common`` holds what they share."""
