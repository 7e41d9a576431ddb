"""RZDG: roadwork-zone detection and geo-localization on the OpenMMLab stack."""
from setuptools import find_packages, setup

setup(
    name='rzdg',
    version='0.1.0',
    description='Roadwork-zone detection and geo-localization (OpenMMLab)',
    packages=find_packages(include=['rzdg', 'rzdg.*']),
    python_requires='>=3.10',
    # Dependencies are pinned in requirements/ and installed by `make setup` in a fixed order
    # (mmcv must be built against the installed torch); nothing is pulled from here.
    install_requires=[],
)
