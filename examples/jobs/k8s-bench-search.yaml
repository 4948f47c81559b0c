# A Kubernetes Indexed Job that runs `godhs bench search` in 8 shards. Pod i (JOB_COMPLETION_INDEX,
# from 0) runs shard i+1 of 8 and writes to the shared volume; afterwards, from any pod or
# machine that mounts it:
#   godhs bench merge /results/val-shard-* --out /results/val
# The image is yours: one with the godhs binary on its PATH (cargo build --release -p godhs)
# and the ProcTHOR data under /data. A failed pod is replaced with one of the same index.
apiVersion: batch/v1
kind: Job
metadata:
  name: godhs-bench-search
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: bench
          image: registry.example.org/godhs:latest
          resources:
            requests: {cpu: "4", memory: 2Gi}
          command: ["/bin/sh", "-c"]
          args:
            - >-
              godhs bench search
              --houses /data/procthor/houses-val.jsonl
              --assets /data/procthor/asset-database.json
              --strategies godhs,coverage,random,oracle,flat,godhs-plus
              --threads 4
              --shard "$((JOB_COMPLETION_INDEX + 1))/8"
              --out "/results/val-shard-$((JOB_COMPLETION_INDEX + 1))" > /dev/null
          volumeMounts:
            - {name: data, mountPath: /data, readOnly: true}
            - {name: results, mountPath: /results}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: godhs-data}
        - name: results
          persistentVolumeClaim: {claimName: godhs-results}
