# One frame split across N pods with a Kubernetes Indexed Job: pod I (JOB_COMPLETION_INDEX,
# 0 .. N-1) renders strip I of N with `restir render --tile env/N` into /out/part-I.exr on a
# shared volume; scripts/k8s/merge-job.yaml then merges the strips into /out/frame.exr.
#
#   kubectl apply -f scripts/k8s/render-indexed-job.yaml
#   kubectl wait --for=condition=complete job/restir-render --timeout=2h
#   kubectl apply -f scripts/k8s/merge-job.yaml
#   kubectl wait --for=condition=complete job/restir-merge --timeout=10m
#
# The frame is then /out/frame.exr on the claim (kubectl cp needs a running pod: copy it
# out through any pod that mounts the claim). A Job's spec cannot be changed: before the
# next frame, kubectl delete job restir-render restir-merge.
#
# To change N: completions, TILES below and the part list in merge-job.yaml must all agree
# (restir merge refuses a missing or overlapping part). Placeholders: the image
# (REGISTRY/restir:TAG, holding /usr/local/bin/restir and the scenes under /opt/restir/assets)
# and the volume (a ReadWriteMany claim that every node can mount: NFS, CephFS, EFS, ...).
# A failed pod is retried with the same index (backoffLimit counts all retries together);
# restir writes each part atomically, so a retried strip never leaves half a file.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: restir-frames
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client    # placeholder: a class that provides ReadWriteMany
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: restir-render
  labels:
    app: restir
spec:
  completionMode: Indexed
  completions: 4          # N, the number of strips
  parallelism: 4          # at most this many strips at once
  backoffLimit: 8
  template:
    metadata:
      labels:
        app: restir
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: REGISTRY/restir:TAG        # placeholder
          env:
            - name: TILES                   # N: must equal completions
              value: "4"
            # Set by the Job controller anyway; declared here so that $(...) below expands.
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
            # On NVIDIA nodes, "graphics" makes the container toolkit mount the Vulkan driver.
            - name: NVIDIA_DRIVER_CAPABILITIES
              value: "compute,graphics,utility"
          command: ["restir"]
          args:
            - render
            - /opt/restir/assets/many-lights.gltf
            - --tile
            - env/$(TILES)                  # restir reads I from JOB_COMPLETION_INDEX
            - -o
            - /out/part-$(JOB_COMPLETION_INDEX).exr
            - --width
            - "1920"
            - --height
            - "1080"
            - --spp
            - "256"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 4Gi
              # nvidia.com/gpu: 1             # a GPU per pod (NVIDIA device plugin)
          volumeMounts:
            - name: frames
              mountPath: /out
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: restir-frames
