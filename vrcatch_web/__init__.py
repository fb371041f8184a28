"""vrcatch_web: teach a KUKA KR6 to catch a thrown ball by demonstration, in the browser."""

__version__ = "0.1.0"
