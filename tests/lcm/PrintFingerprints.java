// For each dualpose LCM class named on the command line prints "name fingerprint resolved": the
// fingerprint (signed decimal) the Java class built by lcm-gen carries, and the class lcm-spy's
// type database (lcm.spy.LCMTypeDatabase, which scans java.class.path exactly as lcm-spy does)
// finds for that fingerprint, or "none". The test compares them with the C++ fingerprints.
// Run as a single-file program: java -cp dualpose_lcm.jar:lcm.jar PrintFingerprints.java NAME...
public class PrintFingerprints {
    public static void main(String[] args) throws Exception {
        lcm.spy.LCMTypeDatabase spy = new lcm.spy.LCMTypeDatabase();
        for (String name : args) {
            long fp = Class.forName("dualpose." + name).getField("LCM_FINGERPRINT").getLong(null);
            Class<?> found = spy.getClassByFingerprint(fp);
            System.out.println(name + " " + fp + " " + (found == null ? "none" : found.getName()));
        }
    }
}
