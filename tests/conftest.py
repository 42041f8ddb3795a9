"""The test suite's tiers (unit/, verification/, system/) share helpers.py from here."""
