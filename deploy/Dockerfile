# siloflow in a container: build from this tree on Debian 12, run siloflowd (or a worker).
#   docker build -f deploy/Dockerfile -t siloflow .
#   docker run -v /srv/siloflow:/var/lib/siloflow -p 7421:7421 siloflow
FROM debian:12 AS build
COPY . /src
WORKDIR /src
# clang, as deploy/run-example.sh: the worker's kernels run 3-4 % faster than with GCC 12.
RUN bash deploy/install-deps.sh \
 && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
      -DSILOFLOW_BUILD_TESTS=OFF -DSILOFLOW_BUILD_BENCH=OFF \
 && cmake --build build --target siloflowd siloflow-worker siloflow

FROM debian:12
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libsqlite3-0 libspdlog1.10 libfmt9 \
      libcpp-httplib0.11 libjs-chart.js \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/server/siloflowd /src/build/worker/siloflow-worker \
     /src/build/client/siloflow /usr/local/bin/
# The volume holds the store and tokens.txt, which must be private (chmod 600): siloflowd refuses a
# tokens file every user may read.
VOLUME /var/lib/siloflow
EXPOSE 7421
# The web view is off unless asked for: add --http 0.0.0.0:7422 to the arguments and -p 7422:7422.
# Inside the container siloflowd listens on every address, which needs TLS or --insecure. The
# default is plain text for a trusted network; for TLS run the image with the arguments
# --tls-cert /var/lib/siloflow/server.crt --tls-key /var/lib/siloflow/server.key (files in the
# volume) instead.
ENTRYPOINT ["siloflowd", "--listen", "0.0.0.0:7421", "--db", "/var/lib/siloflow/runs.sqlite", \
            "--tokens", "/var/lib/siloflow/tokens.txt"]
CMD ["--insecure"]
