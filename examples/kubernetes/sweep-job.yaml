# A sweep on Kubernetes: an Indexed Job whose pod with JOB_COMPLETION_INDEX I
# runs shard I/N of an sqgrasp-sim run and of a reachability map, and a
# merge Job that waits until all N shards' files are there, then merges them.
# docs/sim.md, "Sweeps on a cluster"; docs/robots.md, "Building a map in
# shards".
#
#   kubectl apply -f examples/kubernetes/sweep-job.yaml
#   kubectl wait --for=condition=complete job/sqgrasp-sweep-merge --timeout=24h
#   kubectl cp <any pod that mounts the volume>:/sweep/RESULTS.json RESULTS.json
#
# Needs: an image with sqgrasp installed (`cmake --install build`, binaries
# on PATH; the YCB objects at /data/ycb if --objects points there), and a
# ReadWriteMany volume (NFS, CephFS, ...) for the shards' files. Both write
# their files atomically (a temporary file, then a rename), so a file that is
# there is complete; that is what the merge's init container waits for.
# Without a waiting init container, apply the merge Job only after
# `kubectl wait --for=condition=complete job/sqgrasp-sweep`.
#
# N is in two places that must agree: the ConfigMap's SHARDS and the
# Indexed Job's completions (parallelism is how many run at once).
apiVersion: v1
kind: ConfigMap
metadata:
  name: sqgrasp-sweep
data:
  SHARDS: "8"
  ROUNDS: "100"
  SIM_ARGS: "--scenario packed --objects /data/ycb --max-object-width 0.08"
  REACH_ARGS: "--robot ur5e --resolution 0.05 --threads 2"
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sqgrasp-sweep
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 2Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sqgrasp-sweep
spec:
  completionMode: Indexed  # each pod gets JOB_COMPLETION_INDEX = 0 .. completions-1
  completions: 8           # = SHARDS
  parallelism: 8
  backoffLimitPerIndex: 2  # Kubernetes >= 1.29; older: remove it (backoffLimit counts all pods)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/sqgrasp:0.1.0  # yours
          envFrom:
            - configMapRef:
                name: sqgrasp-sweep
          command: [/bin/sh, -c]
          args:
            - |
              set -e
              I=$JOB_COMPLETION_INDEX
              mkdir -p /sweep/shards
              # SIM_ARGS and REACH_ARGS are lists of words: unquoted on purpose.
              sqgrasp-sim $SIM_ARGS --rounds "$ROUNDS" --shard "$I/$SHARDS" \
                -o "/sweep/shards/sim_${I}_of_${SHARDS}.json"
              sqgrasp reach build $REACH_ARGS --shard "$I/$SHARDS" \
                -o "/sweep/shards/reach_${I}_of_${SHARDS}.map"
          resources:
            requests: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
      volumes:
        - name: sweep
          persistentVolumeClaim:
            claimName: sqgrasp-sweep
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sqgrasp-sweep-merge
spec:
  backoffLimit: 1
  activeDeadlineSeconds: 172800  # give up after 2 days of waiting for shards
  template:
    spec:
      restartPolicy: Never
      initContainers:
        - name: wait-for-shards
          image: registry.example.com/sqgrasp:0.1.0
          envFrom:
            - configMapRef:
                name: sqgrasp-sweep
          command: [/bin/sh, -c]
          args:
            - |
              count() { ls /sweep/shards/$1 2>/dev/null | wc -l; }
              until [ "$(count "sim_*_of_${SHARDS}.json")" -eq "$SHARDS" ] &&
                    [ "$(count "reach_*_of_${SHARDS}.map")" -eq "$SHARDS" ]; do
                sleep 30
              done
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
      containers:
        - name: merge
          image: registry.example.com/sqgrasp:0.1.0
          envFrom:
            - configMapRef:
                name: sqgrasp-sweep
          command: [/bin/sh, -c]
          args:
            - |
              set -e
              # Exit 2 and a message naming the file for a missing, repeated or
              # foreign shard.
              sqgrasp-sim merge -o /sweep/RESULTS.json /sweep/shards/sim_*_of_${SHARDS}.json
              sqgrasp reach merge -o /sweep/reach.map /sweep/shards/reach_*_of_${SHARDS}.map
          volumeMounts:
            - {name: sweep, mountPath: /sweep}
      volumes:
        - name: sweep
          persistentVolumeClaim:
            claimName: sqgrasp-sweep
