"""Regression suites (`skyspec regress`, docs/regress.md): missions x a disturbance grid x seeds.

suite.py     the suite file: missions, grid cells, pass rule (located errors)
prepare.py   each mission planned and compiled once, as the station does
lockstep.py  one flight: the compiled mission in the SITL, stepped in lockstep (deterministic)
flights.py   the unit of work (Task) and its result (Outcome)
engines.py   local worker processes or Ray, a dead worker's flight flown again
runner.py    file -> prepared missions -> flights -> judged cases
results.py   cases, exit code, JUnit XML, the JSON object
report.py    report.md with the PNG plots
"""
