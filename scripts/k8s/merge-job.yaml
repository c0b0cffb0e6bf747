# Merges the strips of scripts/k8s/render-indexed-job.yaml into /out/frame.exr. Apply it
# only after the render Job has completed (a Job cannot wait for another by itself):
#
#   kubectl wait --for=condition=complete job/restir-render --timeout=2h && \
#       kubectl apply -f scripts/k8s/merge-job.yaml
#
# The parts are listed one by one, part-0 .. part-(N-1) for the render Job's N (4 here), not
# globbed: a stale part of an earlier run with another N is never merged in.
apiVersion: batch/v1
kind: Job
metadata:
  name: restir-merge
  labels:
    app: restir
spec:
  backoffLimit: 1
  template:
    metadata:
      labels:
        app: restir
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: REGISTRY/restir:TAG        # placeholder, the render Job's image
          command: ["restir"]
          args:
            - merge
            - /out/part-0.exr
            - /out/part-1.exr
            - /out/part-2.exr
            - /out/part-3.exr
            - -o
            - /out/frame.exr
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: frames
              mountPath: /out
      volumes:
        - name: frames
          persistentVolumeClaim:
            claimName: restir-frames
