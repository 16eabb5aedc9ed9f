"""
Built-in PSO test functions.
"""
from __future__ import annotations
import psofnn._core
from psofnn._core import BenchmarkFunction
__all__: list[str] = ['BenchmarkFunction', 'ackley', 'ellipsoid', 'griewank', 'levy', 'rastrigin', 'rosenbrock', 'schwefel', 'sphere']
ackley: psofnn._core.BenchmarkFunction
ellipsoid: psofnn._core.BenchmarkFunction
griewank: psofnn._core.BenchmarkFunction
levy: psofnn._core.BenchmarkFunction
rastrigin: psofnn._core.BenchmarkFunction
rosenbrock: psofnn._core.BenchmarkFunction
schwefel: psofnn._core.BenchmarkFunction
sphere: psofnn._core.BenchmarkFunction
