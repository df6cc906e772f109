"""Computations that assemble the numbers behind the pages and reports of impact."""
