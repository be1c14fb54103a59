# tunesim on Debian 12, built and run through the same scripts as ./run.sh and ./test.sh.
#   docker build -f docker/Dockerfile -t tunesim .
#   docker run --rm tunesim            # the main job (./run.sh)
#   docker run --rm tunesim ./test.sh  # every test
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /opt/tunesim
COPY scripts/deps.sh scripts/deps.sh
RUN ./scripts/deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && ./scripts/build.sh
CMD ["./run.sh"]
