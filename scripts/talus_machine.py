"""The machine a benchmark or figure was made on, for their headers and footers (no third-party imports).

    from talus_machine import machine   # "host, CPU model, N cores, platform"
"""
import os
import platform


def machine():
    """Host, CPU model (from /proc/cpuinfo), core count and platform string."""
    cpu = platform.processor() or platform.machine() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.node()}, {cpu}, {os.cpu_count()} cores, {platform.platform()}"
