# Render an `sgcal dataset` on Kubernetes: an Indexed Job renders K shards in
# parallel onto a shared volume (pod with completion index I runs
# `sgcal dataset --shard I/K`, frames [I*COUNT/K, (I+1)*COUNT/K)), then a
# second Job merges them into one dataset, byte-identical to a single run of
# all COUNT frames, and verifies every checksum. See deploy/k8s/README.md.
#
# Two stages in this one file, picked by label (Kubernetes has no Job
# dependencies, so the merge is applied once the render Job is complete):
#
#   kubectl apply -f deploy/k8s/dataset-job.yaml -l app.kubernetes.io/component=render
#   kubectl wait --for=condition=complete --timeout=24h job/sgcal-dataset-render
#   kubectl apply -f deploy/k8s/dataset-job.yaml -l app.kubernetes.io/component=merge
#   kubectl wait --for=condition=complete --timeout=1h job/sgcal-dataset-merge
#   kubectl logs job/sgcal-dataset-merge        # "... every checksum matches"
#
# What you change (each marked CHANGE below):
#   - image: the sgcal image (both Jobs), with `sgcal` on its PATH and `sh`;
#   - COUNT, SEED, WORKERS (render Job env);
#   - completions (= K shards) and parallelism (render Job), and SHARDS = K in
#     BOTH Jobs;
#   - OUT, the dataset's folder on the volume (both Jobs): one per dataset;
#   - the volume's size and storageClassName, the spec in the ConfigMap.
#
# Resumable: a pod that fails, is evicted or whose node dies is replaced with
# the same completion index and runs the same command on the same
# $OUT/shard-I: sgcal resumes the shard (a finished one answers "already
# complete", exit 0). Re-applying the merge Job (after deleting the old one)
# is safe as well. Values reach sgcal as separate arguments ($(VAR) is
# expanded by the kubelet, not by a shell).
---
# The shared output volume. All render pods write to it at once, possibly from
# different nodes: it needs ReadWriteMany (NFS, CephFS, EFS, Filestore, ...).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sgcal-dataset
  labels:
    app.kubernetes.io/name: sgcal-dataset
    app.kubernetes.io/component: render
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: nfs-client        # CHANGE: a ReadWriteMany class of your cluster
  resources:
    requests:
      storage: 100Gi                    # CHANGE: roughly COUNT x (frame size, ~1-3 MB at 1080p)
---
# The randomisation spec (`sgcal dataset --randomize`); `sgcal dataset
# --print-default-spec` lists every key. Omitted keys keep their defaults.
apiVersion: v1
kind: ConfigMap
metadata:
  name: sgcal-dataset-spec
  labels:
    app.kubernetes.io/name: sgcal-dataset
    app.kubernetes.io/component: render
data:
  spec.yaml: |                          # CHANGE: your spec
    cameras: {width: 160, height: 120}
    render: {samples_per_pixel: 2, shading: flat}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sgcal-dataset-render
  labels:
    app.kubernetes.io/name: sgcal-dataset
    app.kubernetes.io/component: render
spec:
  completionMode: Indexed               # pod I gets JOB_COMPLETION_INDEX=I (0..completions-1)
  completions: 8                        # CHANGE: K, the number of shards (<= COUNT); = SHARDS below
  parallelism: 4                        # CHANGE: shards rendering at the same time
  backoffLimit: 16                      # container restarts allowed over the whole Job; raise it with K
  # backoffLimitPerIndex: 3             # Kubernetes >= 1.29: a limit per shard instead (needs restartPolicy: Never)
  # ttlSecondsAfterFinished: 86400      # deletes the finished Job; keep it unset until `kubectl wait` has seen it
  template:
    spec:
      restartPolicy: OnFailure          # a failed shard restarts in place and resumes
      containers:
        - name: render
          image: registry.example.com/sgcal:latest   # CHANGE: your sgcal image
          env:
            - name: COUNT                # CHANGE: frames in the whole dataset (all shards)
              value: "1000"
            - name: SHARDS               # CHANGE: K, must equal spec.completions
              value: "8"
            - name: SEED                 # CHANGE: seed of every draw (same seed + COUNT = same dataset)
              value: "1"
            - name: WORKERS              # CHANGE: rendering threads per pod (1-64), match the cpu request
              value: "4"
            - name: OUT                  # CHANGE: this dataset's folder on the volume (same in the merge Job)
              value: /data/sgcal-dataset
            # JOB_COMPLETION_INDEX is added by the Job controller (completionMode: Indexed).
          command: ["sgcal"]
          args:
            - dataset
            - --count
            - $(COUNT)
            - --shard
            - $(JOB_COMPLETION_INDEX)/$(SHARDS)
            - --out
            - $(OUT)/shard-$(JOB_COMPLETION_INDEX)
            - --seed
            - $(SEED)
            - --randomize
            - /etc/sgcal/spec.yaml
            - --workers
            - $(WORKERS)
          resources:
            requests: {cpu: "4", memory: 4Gi}   # CHANGE: cpu = WORKERS
            limits: {memory: 8Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: spec, mountPath: /etc/sgcal, readOnly: true}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: sgcal-dataset}
        - name: spec
          configMap: {name: sgcal-dataset-spec}
---
# The follow-up: merge $OUT/shard-0 .. shard-(K-1) into $OUT/dataset, then
# verify it. Apply it only after the render Job is complete (commands above);
# `merge` refuses missing or unfinished shards (the pod fails, nothing is
# written), so an early apply does no harm: delete the Job and apply again.
apiVersion: batch/v1
kind: Job
metadata:
  name: sgcal-dataset-merge
  labels:
    app.kubernetes.io/name: sgcal-dataset
    app.kubernetes.io/component: merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: registry.example.com/sgcal:latest   # CHANGE: the same image as the render Job
          env:
            - name: SHARDS               # CHANGE: K, the render Job's completions
              value: "8"
            - name: OUT                  # CHANGE: the render Job's OUT
              value: /data/sgcal-dataset
          # A fixed script: SHARDS and OUT are only ever expanded inside double
          # quotes, SHARDS is checked to be a number first.
          command:
            - sh
            - -c
            - |
              set -eu
              case "$SHARDS" in ''|*[!0-9]*) echo "SHARDS: expected a number, got '$SHARDS'" >&2; exit 2;; esac
              set --
              i=0
              while [ "$i" -lt "$SHARDS" ]; do set -- "$@" "$OUT/shard-$i"; i=$((i + 1)); done
              sgcal dataset merge --out "$OUT/dataset" "$@"
              exec sgcal dataset verify "$OUT/dataset"
          resources:
            requests: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: sgcal-dataset}
