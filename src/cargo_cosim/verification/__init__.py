"""Cross-tool verification: the same SSP files run by our master, by third-party hosts and against references.

Each check returns :class:`~cargo_cosim.verification.rows.CheckRow` rows (tool, quantity, value, reference,
error, tolerance, pass); ``cargo-cosim verify`` collects them into a report, the tests in
``tests/verification`` assert them.
"""
