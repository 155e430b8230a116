# Render one picture on Kubernetes in 16 tiles, then merge them.
#
# Three objects, each labelled with the step it belongs to:
#   1. strahl-farm    a PersistentVolumeClaim that every pod mounts at /farm
#                     (scenes in /farm/scenes, tiles in /farm/parts, the
#                     picture in /farm/out). ReadWriteMany, because the pods
#                     of the tile Job run at the same time, on several nodes.
#   2. strahl-tiles   an Indexed Job: 16 completions, pod I renders tile I of
#                     16 (--tile I/16) into /farm/parts/part.I.exr.
#   3. strahl-merge   a Job of one pod that merges the 16 parts into
#                     /farm/out/seed.png. A Job cannot wait for another, so it
#                     is created only after the tile Job has completed.
#
# Steps (the image and the storage class are yours to fill in):
#
#   kubectl apply -f k8s-indexed-job.yaml -l strahl-step=storage
#   # copy the scene into the volume, for example through a pod that mounts
#   # it: kubectl cp scenes/seed.yaml SOME-POD:/farm/scenes/seed.yaml
#   kubectl apply -f k8s-indexed-job.yaml -l strahl-step=tiles
#   kubectl wait --for=condition=complete job/strahl-tiles --timeout=2h
#   kubectl apply -f k8s-indexed-job.yaml -l strahl-step=merge
#   kubectl wait --for=condition=complete job/strahl-merge --timeout=30m
#
# If a tile fails for good, job/strahl-tiles gets condition=Failed instead;
# `kubectl wait --for=condition=failed` (or a timeout) tells a script to stop.
# A second try of the whole Job re-renders only the missing tiles, because of
# --skip-existing (and outputs are written atomically, so a killed pod
# leaves no half-written part).
#
# To render frames instead of tiles, use "--frame", "$(JOB_COMPLETION_INDEX)"
# and "-o", "/farm/out/shot.####.png", and set completions to the number of
# frames.
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: strahl-farm
  labels:
    strahl-step: storage
spec:
  accessModes: [ReadWriteMany]
  # storageClassName: nfs-client   # a class that offers ReadWriteMany
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: strahl-tiles
  labels:
    strahl-step: tiles
spec:
  completionMode: Indexed
  # One completion per tile: indexes 0 to 15. Keep it equal to the N of
  # --tile I/N below.
  completions: 16
  # Pods that run at the same time.
  parallelism: 8
  # Retries of failed pods, for all indexes together.
  backoffLimit: 16
  # What a failed pod's exit status means (needs restartPolicy: Never):
  # 1 (scene or input error) and 2 (usage error) fail the same way on every
  # try, so they end the Job at once. Other statuses (3: the output could
  # not be written, 130: stopped by SIGTERM, 137: killed) count against
  # backoffLimit and the tile is retried. A pod evicted or preempted by the
  # cluster (DisruptionTarget) is retried without counting.
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          containerName: strahl
          operator: In
          values: [1, 2]
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
  ttlSecondsAfterFinished: 86400
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: strahl
          image: registry.example.com/strahl:latest   # an image with strahl on its PATH
          env:
            # The Job controller sets JOB_COMPLETION_INDEX itself (Kubernetes
            # 1.22 and later); naming it here makes $(JOB_COMPLETION_INDEX)
            # below expand on any version that has Indexed Jobs.
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          # Kubernetes replaces $(JOB_COMPLETION_INDEX) in the command; no
          # shell is needed. --threads matches the CPUs the pod asks for:
          # strahl would otherwise start one thread per core of the node.
          command:
            - strahl
            - render
            - /farm/scenes/seed.yaml
            - -o
            - /farm/parts/part.$(JOB_COMPLETION_INDEX).exr
            - --tile
            - $(JOB_COMPLETION_INDEX)/16
            - --threads
            - "4"
            - --skip-existing
            - --progress
            - json
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
            limits:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: farm
              mountPath: /farm
      volumes:
        - name: farm
          persistentVolumeClaim:
            claimName: strahl-farm
---
apiVersion: batch/v1
kind: Job
metadata:
  name: strahl-merge
  labels:
    strahl-step: merge
spec:
  backoffLimit: 2
  podFailurePolicy:
    rules:
      # 1: the parts do not fit together (another scene, an overlap, a gap).
      - action: FailJob
        onExitCodes:
          containerName: merge
          operator: In
          values: [1, 2]
  ttlSecondsAfterFinished: 86400
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/strahl:latest
          # A shell expands the list of parts.
          command: [/bin/sh, -c]
          args:
            - |
              set -e
              mkdir -p /farm/out
              exec strahl merge /farm/out/seed.png /farm/parts/part.*.exr
          resources:
            requests:
              cpu: "1"
              memory: 2Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: farm
              mountPath: /farm
      volumes:
        - name: farm
          persistentVolumeClaim:
            claimName: strahl-farm
