"""``python -m nctraj`` runs the command line."""
from nctraj.cli import main

main(prog_name="nctraj")
