"""praytools: what pray's study scripts (tools/*.py) share.

    praytools.machine  the CPU and the build a figure was taken on
    praytools.runs     `pray render` and `pray compare` processes and their JSON
    praytools.cli      a study's command line (--pray, --out)

The scripts in tools/ import it as a package (`from praytools.runs import
render`): Python puts a script's own folder, tools/, first on its path.
Third-party modules the scripts use are in tools/requirements.txt.
"""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
