"""Studies over the library (fits, sensitivity and transfer studies, benchmarks and scaling): the library side of the scripts in ``experiments/``. Nothing in the runtime imports this package."""
