"""Suite-wide settings: under CI (CI=true) hypothesis runs derandomized, so a submission is
judged on the same examples every time; locally it keeps exploring new ones."""
import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
