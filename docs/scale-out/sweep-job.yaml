apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: quadctl-sweep
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: quadctl-sweep
spec:
  completionMode: Indexed
  completions: 16          # n, the number of shards
  parallelism: 8           # how many shards run at once
  backoffLimitPerIndex: 2  # retry a failed shard alone (Kubernetes ≥ 1.29)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: registry.example.com/quadctl:0.1.0
          env:
            - name: SHARDS
              value: "16"  # keep equal to completions
            - name: RAYON_NUM_THREADS
              value: "4"   # equal to the CPU limit
          command: ["/bin/sh", "-c"]
          args:
            - >-
              quadctl sweep
              --seeds 1..1001 --mass-variation 0..4 --mass-steps 5
              --spec /data/spec.toml --scenario /data/scenario.toml
              --out /data/shards
              --shard "$((JOB_COMPLETION_INDEX + 1))/$SHARDS"
          resources:
            requests: { cpu: "4", memory: 512Mi }
            limits: { cpu: "4", memory: 512Mi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: quadctl-sweep
