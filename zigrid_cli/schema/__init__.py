"""The user contract, declared once: scenario and sweep files (pydantic)."""
