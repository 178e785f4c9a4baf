"""Certificates over regions and matrices: intervals, point re-evaluation, region covers, local certificates, roots,
LMIs with exact re-checks, vertex reduction, SMT cross-checks."""
