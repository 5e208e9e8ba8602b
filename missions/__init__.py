"""The shared mission model: world, regions, geodesy, STL language, robustness, plans.

Needs nothing beyond numpy and a YAML parser; every other room stands on it.
"""
