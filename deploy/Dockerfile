# One image for the four artprof services (deploy/compose.yaml runs one container of it each).
# It installs the way the README does (scripts/setup.sh): the system packages (SWI-Prolog, Mesa
# EGL/OSMesa for headless MuJoCo, python3-venv), a virtual environment in /artprof/.venv, torch
# pinned first, then artprof itself (`pip install -e .`).
#
#   docker build -f deploy/Dockerfile -t artprof .        # from the repository root
#
# Build context: the repository root; deploy/Dockerfile.dockerignore keeps .venv and .git out.
FROM debian:bookworm-slim

# The CPU build of torch: PyPI's Linux wheel brings several GB of CUDA libraries that a
# container without a GPU never uses. --build-arg TORCH_INDEX_URL=https://pypi.org/simple for it.
ARG TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu

ENV DEBIAN_FRONTEND=noninteractive \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONUNBUFFERED=1 \
    MUJOCO_GL=egl \
    XDG_STATE_HOME=/var/lib/artprof

WORKDIR /artprof

# The system packages of scripts/setup.sh, plus Python itself (the slim image has none). This
# layer and the next survive source edits, so a rebuild does not download them again.
RUN apt-get update -qq \
    && apt-get install -y -qq --no-install-recommends \
        ca-certificates python3 python3-venv \
        swi-prolog-nox libegl1 libegl-mesa0 libgl1 libosmesa6 libglx-mesa0 \
    && rm -rf /var/lib/apt/lists/*

# torch first and pinned, as scripts/setup.sh does (the same pin as pyproject.toml).
RUN python3 -m venv .venv \
    && .venv/bin/pip install -q --index-url "$TORCH_INDEX_URL" "torch==2.13.0"

COPY . .

# The README's install: it finds the system packages and torch in place and installs artprof.
RUN bash scripts/setup.sh

ENV PATH=/artprof/.venv/bin:$PATH
# Overridden per service by deploy/compose.yaml.
CMD ["python", "-m", "services.knowledge", "--help"]
