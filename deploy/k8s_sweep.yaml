# A campaign on Kubernetes: an Indexed Job runs one shard per completion index, and a second Job
# merges the shards once the first has completed (kubectl wait, below). Every pod mounts the
# same volume: the campaign, its scenario and models under /work, the results under /results.
#
#   kubectl apply -f deploy/k8s_sweep.yaml      # both Jobs; the merge starts suspended
#   kubectl wait --for=condition=complete job/detumble-sweep --timeout=2h
#   kubectl patch job detumble-merge --type=merge -p '{"spec":{"suspend":false}}'
#   kubectl logs job/detumble-merge
#
# The image needs `detumble` on PATH (e.g. a Debian image with `cargo install --path
# crates/detumble-cli` copied in); the claim `detumble-work` must be ReadWriteMany.
apiVersion: batch/v1
kind: Job
metadata:
  name: detumble-sweep
  labels: { app: detumble, step: sweep }
spec:
  completionMode: Indexed
  completions: 8          # COUNT: the number of shards
  parallelism: 8
  backoffLimit: 2
  template:
    metadata:
      labels: { app: detumble, step: sweep }
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: detumble:latest
          resources:
            requests: { cpu: "2", memory: 1Gi }
          env:
            - name: COUNT
              value: "8"   # keep equal to spec.completions
          command: ["/bin/sh", "-c"]
          # JOB_COMPLETION_INDEX is set by Kubernetes for Indexed Jobs (0..COUNT-1). Exit 3 (a
          # run invalid) still wrote every row: the shard is done (the merge reports it).
          args:
            - >-
              detumble sweep /work/campaigns/robustness_planar.toml
              --shard "$JOB_COMPLETION_INDEX/$COUNT" --jobs 2 --quiet
              --out "/results/robustness/shard-$JOB_COMPLETION_INDEX";
              s=$?; [ "$s" -eq 3 ] && s=0; exit "$s"
          volumeMounts:
            - { name: work, mountPath: /work, readOnly: true }
            - { name: results, mountPath: /results }
      volumes:
        - name: work
          persistentVolumeClaim: { claimName: detumble-work }
        - name: results
          persistentVolumeClaim: { claimName: detumble-results }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: detumble-merge
  labels: { app: detumble, step: merge }
spec:
  suspend: true           # resumed after job/detumble-sweep completes (see the top)
  backoffLimit: 0
  template:
    metadata:
      labels: { app: detumble, step: merge }
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: detumble:latest
          command: ["/bin/sh", "-c"]
          # The shard directories in index order; merge refuses a missing or duplicated run.
          args:
            - >-
              exec detumble merge $(ls -d /results/robustness/shard-* | sort -V)
              --out /results/robustness/merged --quiet
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: detumble-results }
