"""The cab display in a real headless Chromium, shared by its tests and its benchmark.

Debian's chromium and chromium-driver (scripts/debian-packages.txt) driven by Selenium;
`Service` is given the driver's path so Selenium never tries to download one.
"""

from __future__ import annotations

from contextlib import contextmanager
import socket

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

CHROMEDRIVER = '/usr/bin/chromedriver'
CHROMIUM = '/usr/bin/chromium'


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@contextmanager
def chromium(width: int = 1024, height: int = 600, zoom: float = 1.0):
    """A headless Chromium on a `width` x `height` screen at `zoom` (2.0: 200 %, which
    leaves the page width / zoom x height / zoom CSS pixels, as a browser's zoom does)."""
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ('--headless=new', '--no-sandbox', '--disable-gpu',
                     '--disable-dev-shm-usage', f'--window-size={width},{height}'):
        options.add_argument(argument)
    driver = webdriver.Chrome(options=options, service=Service(CHROMEDRIVER))
    try:
        driver.execute_cdp_cmd('Emulation.setDeviceMetricsOverride', {
            'width': round(width / zoom), 'height': round(height / zoom),
            'deviceScaleFactor': zoom, 'mobile': False})
        yield driver
    finally:
        driver.quit()
