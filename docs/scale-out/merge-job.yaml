apiVersion: batch/v1
kind: Job
metadata:
  name: quadctl-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/quadctl:0.1.0
          command: ["/bin/sh", "-c"]
          args:
            - quadctl merge --out /data/results /data/shards/sweep-*-of-16.csv
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: quadctl-sweep
