"""The vocabulary every layer speaks: errors, results, tolerances, obligations, gain files, the safe expression
reader, the disk cache, output files and the offline mode of recheck. Imports nothing else of lyapcert."""
