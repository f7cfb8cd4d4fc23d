"""What CI needs around the compiler: `batch` (one job per spec, in parallel processes, with
typed results), `depfile` (Make/Ninja dependencies), `junit` (JUnit XML reports)."""
